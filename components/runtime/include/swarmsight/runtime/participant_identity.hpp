#pragma once
// Who a participant is, as it announces itself in USER_DATA (leader election,
// discovery events and tools read it); no Fast DDS needed to use it.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace swarmsight::runtime {

/// What a participant announces in USER_DATA, read back by leader election
/// and tools: "enclave=/;swarmsight.drone_id=<id>;swarmsight.can_lead=<0|1>;".
struct ParticipantIdentity {
  uint32_t drone_id = 0;
  bool can_lead = true;
  std::string role = "drone";  ///< drone | sim | tool
};
std::vector<uint8_t> encode_user_data(const ParticipantIdentity& id);
/// Parses USER_DATA; nullopt if it is not a swarmsight participant.
std::optional<ParticipantIdentity> decode_user_data(const std::vector<uint8_t>& data);

}  // namespace swarmsight::runtime
