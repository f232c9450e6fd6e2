#include "swarmsight/election/election.hpp"

#include <algorithm>

namespace swarmsight::election {

bool Election::on_announcement(uint32_t leader_id, uint64_t term, double now) {
  if (leader_id == self_) return true;
  if (!bound_.admit(term, now)) {
    ++terms_refused_;
    return false;
  }
  announced_[leader_id] = std::max(announced_[leader_id], term);
  max_term_ = std::max(max_term_, term);
  return true;
}

bool Election::alive(uint32_t id) const {
  if (id == self_) return true;
  for (const auto& [k, p] : peers_)
    if (p.drone_id == id) return true;
  return false;
}

std::vector<uint32_t> Election::live_members() const {
  std::vector<uint32_t> out{self_};
  for (const auto& [k, p] : peers_) out.push_back(p.drone_id);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

Decision Election::evaluate(double now) {
  // Forget announcements of leaders that are gone.
  for (auto it = announced_.begin(); it != announced_.end();)
    it = alive(it->first) ? std::next(it) : announced_.erase(it);

  // The strongest live announced leader other than us: highest term, then lowest id.
  std::optional<std::pair<uint64_t, uint32_t>> other;  // (term, id)
  for (const auto& [id, term] : announced_)
    if (!other || term > other->first || (term == other->first && id < other->second)) other = {{term, id}};

  Decision next = current_;
  if (current_.is_leader) {
    const bool yield = other && (other->first > current_.term ||
                                 (other->first == current_.term && other->second < self_));
    if (yield || !self_can_lead_) {
      next = {false, other ? std::optional<uint32_t>(other->second) : std::nullopt, other ? other->first : 0};
    }
  } else if (other) {
    next = {false, other->second, other->first};
  } else {
    // No live leader: the lowest live candidate takes over (after the start-up grace).
    std::optional<uint32_t> lowest;
    if (self_can_lead_) lowest = self_;
    for (const auto& [k, p] : peers_)
      if (p.can_lead && (!lowest || p.drone_id < *lowest)) lowest = p.drone_id;
    if (lowest && *lowest == self_ && grace_started() && now - start_ >= grace_) {
      next = {true, self_, max_term_ + 1};
    } else {
      next = {false, std::nullopt, current_.term};
    }
  }
  if (next.is_leader != current_.is_leader || next.leader_id != current_.leader_id || next.term != current_.term)
    ++changes_;
  max_term_ = std::max(max_term_, next.term);
  bound_.admit(next.term, now);  // our own term is the reference too
  current_ = next;
  return current_;
}

}  // namespace swarmsight::election
