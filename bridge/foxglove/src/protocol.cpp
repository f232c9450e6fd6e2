#include "swarmsight/foxglove/protocol.hpp"

#include <nlohmann/json.hpp>
#include <stdexcept>

#include "swarmsight/ros2/message_definitions.hpp"

namespace swarmsight::foxglove {

using nlohmann::json;

std::optional<Channel> ChannelTable::add(const std::string& topic, const std::string& ros_type) {
  if (find_topic(topic)) return std::nullopt;
  auto def = ros2::full_message_definition(ros_type);
  if (!def) return std::nullopt;
  Channel c;
  c.id = next_id_++;
  c.topic = topic;
  c.ros_type = ros_type;
  c.schema_name = ros_type;
  c.schema = *def;
  by_id_[c.id] = c;
  return c;
}

uint32_t ChannelTable::remove(const std::string& topic) {
  for (auto it = by_id_.begin(); it != by_id_.end(); ++it)
    if (it->second.topic == topic) {
      const uint32_t id = it->first;
      by_id_.erase(it);
      return id;
    }
  return 0;
}

const Channel* ChannelTable::find(uint32_t id) const {
  auto it = by_id_.find(id);
  return it == by_id_.end() ? nullptr : &it->second;
}

const Channel* ChannelTable::find_topic(const std::string& topic) const {
  for (const auto& [id, c] : by_id_)
    if (c.topic == topic) return &c;
  return nullptr;
}

std::vector<Channel> ChannelTable::all() const {
  std::vector<Channel> out;
  for (const auto& [id, c] : by_id_) out.push_back(c);
  return out;
}

std::string server_info_json(const std::string& name, bool sim_time, const std::string& session_id) {
  json j = {{"op", "serverInfo"},
            {"name", name},
            {"capabilities", sim_time ? json::array({"time"}) : json::array()},
            {"supportedEncodings", json::array()},
            {"metadata", {{"ROS_DISTRO", "humble"}}},
            {"sessionId", session_id}};
  return j.dump();
}

std::string advertise_json(const std::vector<Channel>& channels) {
  json arr = json::array();
  for (const auto& c : channels)
    arr.push_back({{"id", c.id},
                   {"topic", c.topic},
                   {"encoding", "cdr"},
                   {"schemaName", c.schema_name},
                   {"schema", c.schema},
                   {"schemaEncoding", "ros2msg"}});
  return json{{"op", "advertise"}, {"channels", arr}}.dump();
}

std::string unadvertise_json(const std::vector<uint32_t>& channel_ids) {
  return json{{"op", "unadvertise"}, {"channelIds", channel_ids}}.dump();
}

std::string status_json(StatusLevel level, const std::string& message) {
  return json{{"op", "status"}, {"level", static_cast<int>(level)}, {"message", message}}.dump();
}

namespace {
void put_u32(std::vector<uint8_t>& b, uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<uint8_t>(v >> (8 * i)));
}
void put_u64(std::vector<uint8_t>& b, uint64_t v) {
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<uint8_t>(v >> (8 * i)));
}
uint32_t get_id(const json& j, const char* key, const char* what) {
  if (!j.contains(key) || !j[key].is_number_unsigned() || j[key].get<uint64_t>() > 0xffffffffULL)
    throw std::invalid_argument(std::string(what) + ": '" + key + "' must be an unsigned 32-bit integer");
  return j[key].get<uint32_t>();
}
}  // namespace

std::vector<uint8_t> message_data_frame(uint32_t subscription_id, uint64_t receive_time_ns, const uint8_t* payload,
                                        size_t size) {
  std::vector<uint8_t> b;
  b.reserve(13 + size);
  b.push_back(static_cast<uint8_t>(ServerOp::kMessageData));
  put_u32(b, subscription_id);
  put_u64(b, receive_time_ns);
  b.insert(b.end(), payload, payload + size);
  return b;
}

std::vector<uint8_t> time_frame(uint64_t time_ns) {
  std::vector<uint8_t> b;
  b.push_back(static_cast<uint8_t>(ServerOp::kTime));
  put_u64(b, time_ns);
  return b;
}

ClientMessage parse_client_message(const std::string& text) {
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw std::invalid_argument("message is not a JSON object");
  if (!j.contains("op") || !j["op"].is_string()) throw std::invalid_argument("message has no string 'op'");
  const std::string op = j["op"].get<std::string>();
  if (op == "subscribe") {
    if (!j.contains("subscriptions") || !j["subscriptions"].is_array())
      throw std::invalid_argument("subscribe: 'subscriptions' must be an array");
    Subscribe s;
    for (const auto& e : j["subscriptions"]) {
      if (!e.is_object()) throw std::invalid_argument("subscribe: each subscription must be an object");
      s.subscriptions.push_back({get_id(e, "id", "subscribe"), get_id(e, "channelId", "subscribe")});
    }
    return s;
  }
  if (op == "unsubscribe") {
    if (!j.contains("subscriptionIds") || !j["subscriptionIds"].is_array())
      throw std::invalid_argument("unsubscribe: 'subscriptionIds' must be an array");
    Unsubscribe u;
    for (const auto& e : j["subscriptionIds"]) {
      if (!e.is_number_unsigned() || e.get<uint64_t>() > 0xffffffffULL)
        throw std::invalid_argument("unsubscribe: subscription ids must be unsigned 32-bit integers");
      u.subscription_ids.push_back(e.get<uint32_t>());
    }
    return u;
  }
  return Unsupported{op};
}

std::optional<uint64_t> clock_cdr_to_ns(const uint8_t* d, size_t size) {
  if (size < 12) return std::nullopt;
  // Encapsulation: 0x00 0x00 = CDR big endian, 0x00 0x01 = CDR little endian.
  if (d[0] != 0 || (d[1] != 0 && d[1] != 1)) return std::nullopt;
  const bool le = d[1] == 1;
  auto u32 = [&](size_t off) {
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(d[off + (le ? i : 3 - i)]) << (8 * i);
    return v;
  };
  const int32_t sec = static_cast<int32_t>(u32(4));
  const uint32_t nsec = u32(8);
  if (sec < 0 || nsec >= 1000000000u) return std::nullopt;
  return static_cast<uint64_t>(sec) * 1000000000ULL + nsec;
}

size_t SendQueue::push(Frame f, bool droppable) {
  size_t dropped = 0;
  const size_t n = f.bytes.size();
  // Make room: drop the oldest droppable frames first.
  while (!q_.empty() && (q_.size() + 1 > max_frames_ || bytes_ + n > max_bytes_)) {
    auto it = q_.begin();
    while (it != q_.end() && !it->droppable) ++it;
    if (it == q_.end()) break;  // only control frames left: keep them
    bytes_ -= it->f.bytes.size();
    q_.erase(it);
    ++dropped;
  }
  if (droppable && (q_.size() + 1 > max_frames_ || bytes_ + n > max_bytes_)) {
    ++dropped;  // the new frame itself does not fit (larger than the byte bound)
  } else {
    bytes_ += n;
    q_.push_back({std::move(f), droppable});
  }
  dropped_ += dropped;
  return dropped;
}

std::optional<Frame> SendQueue::pop() {
  if (q_.empty()) return std::nullopt;
  Frame f = std::move(q_.front().f);
  bytes_ -= f.bytes.size();
  q_.pop_front();
  return f;
}

std::vector<std::string> ClientState::apply(const ClientMessage& m, const ChannelTable& channels) {
  std::vector<std::string> status;
  if (const auto* s = std::get_if<Subscribe>(&m)) {
    for (const auto& one : s->subscriptions) {
      if (!channels.find(one.channel_id)) {
        status.push_back(status_json(StatusLevel::kWarning,
                                     "subscribe: no channel " + std::to_string(one.channel_id) + " (ignored)"));
      } else if (subs_.count(one.id)) {
        status.push_back(status_json(StatusLevel::kWarning,
                                     "subscribe: subscription id " + std::to_string(one.id) + " is already in use"));
      } else {
        subs_[one.id] = one.channel_id;
      }
    }
  } else if (const auto* u = std::get_if<Unsubscribe>(&m)) {
    for (uint32_t id : u->subscription_ids)
      if (!subs_.erase(id))
        status.push_back(
            status_json(StatusLevel::kWarning, "unsubscribe: no subscription " + std::to_string(id) + " (ignored)"));
  } else if (const auto* x = std::get_if<Unsupported>(&m)) {
    status.push_back(status_json(StatusLevel::kWarning, "op '" + x->op + "' is not supported by this server"));
  }
  return status;
}

std::vector<uint32_t> ClientState::subscriptions_of(uint32_t channel_id) const {
  std::vector<uint32_t> out;
  for (const auto& [sub, ch] : subs_)
    if (ch == channel_id) out.push_back(sub);
  return out;
}

void ClientState::channel_removed(uint32_t channel_id) {
  for (auto it = subs_.begin(); it != subs_.end();) it = it->second == channel_id ? subs_.erase(it) : std::next(it);
}

}  // namespace swarmsight::foxglove
