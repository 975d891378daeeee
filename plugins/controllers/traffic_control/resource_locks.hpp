// The resource-locking protocol of traffic_control, apart from any robot or map: mutual
// exclusion over numbered resources among agents that exchange nothing but their whole
// current claims (what they hold, what they request), so that a lost, late, reordered or
// repeated message only ever delays a grant.
//
// Each agent keeps a Lamport clock. A request gets the stamp clock + 1, and hearing any claim
// raises the clock to at least the claim's. Agent i takes the resources of its request
// (stamp T) when, for every other agent j, the newest claim it knows of j was issued with a
// clock >= T and shows j neither holding any of them nor requesting any of them with
// priority, a lower (stamp, agent index). Held resources beat any request. Releasing is
// dropping a resource from the next claim. docs/examples/traffic-control.md proves that two
// agents never hold one resource at the same time.
#pragma once

#include <cereal/types/vector.hpp>

#include <algorithm>
#include <cstdint>
#include <optional>
#include <vector>

namespace ascari::traffic {

using Resource = std::uint32_t;

// One agent's claims as it issued them; others relay them unchanged, so that they cross a
// network whose agents are not all in range of each other.
struct Claims {
  std::uint32_t origin = 0;          // the issuing agent's index among the world's agents
  std::uint64_t sequence = 0;        // the origin's count of its issues: the higher, the newer
  std::uint64_t clock = 0;           // the origin's Lamport clock when it issued them
  std::vector<Resource> held;        // sorted
  std::uint64_t stamp = 0;           // of the pending request; 0: no request
  std::vector<Resource> requested;   // sorted: all of them or none are granted
  template <class Archive>
  void serialize(Archive& a) {
    a(origin, sequence, clock, held, stamp, requested);
  }
};

inline bool overlap(const std::vector<Resource>& a, const std::vector<Resource>& b) {
  auto i = a.begin(), j = b.begin();
  while (i != a.end() && j != b.end()) {
    if (*i == *j) return true;
    if (*i < *j) ++i;
    else ++j;
  }
  return false;
}

class ResourceLocks {
public:
  // `self` is this agent's index among `agents`; it starts holding `held`.
  ResourceLocks(std::uint32_t self, std::size_t agents, std::vector<Resource> held) : known_(agents) {
    own_.origin = self;
    own_.held = std::move(held);
    std::sort(own_.held.begin(), own_.held.end());
    own_.held.erase(std::unique(own_.held.begin(), own_.held.end()), own_.held.end());
  }

  // Keeps `claims` when they are the newest heard from their origin, and says so; older ones
  // (a reordering), repeats and this agent's own are dropped, but every claim still moves
  // the clock.
  bool hear(const Claims& claims) {
    own_.clock = std::max(own_.clock, claims.clock);
    if (claims.origin >= known_.size() || claims.origin == own_.origin) return false;
    std::optional<Claims>& known = known_[claims.origin];
    if (known && known->sequence >= claims.sequence) return false;
    known = claims;
    return true;
  }

  // Replaces any pending request; a new set of resources always gets a new stamp, so that
  // what a stamp asks for never changes.
  void request(std::vector<Resource> resources) {
    std::sort(resources.begin(), resources.end());
    resources.erase(std::unique(resources.begin(), resources.end()), resources.end());
    own_.requested = std::move(resources);
    own_.stamp = ++own_.clock;
  }
  void withdraw() {
    own_.requested.clear();
    own_.stamp = 0;
  }

  // Takes the requested resources if the claims known of every other agent allow it.
  bool try_acquire() {
    if (!pending()) return false;
    for (std::uint32_t k = 0; k < known_.size(); ++k) {
      if (k == own_.origin) continue;
      const std::optional<Claims>& other = known_[k];
      if (!other || other->clock < own_.stamp) return false;  // it may not have seen our request yet
      if (overlap(other->held, own_.requested)) return false;
      const bool first = other->stamp < own_.stamp || (other->stamp == own_.stamp && k < own_.origin);
      if (other->stamp != 0 && first && overlap(other->requested, own_.requested)) return false;
    }
    acquire_unchecked();
    return true;
  }
  // Takes them without asking anyone: only for a baseline that ignores the protocol.
  void acquire_unchecked() {
    own_.held.insert(own_.held.end(), own_.requested.begin(), own_.requested.end());
    std::sort(own_.held.begin(), own_.held.end());
    own_.held.erase(std::unique(own_.held.begin(), own_.held.end()), own_.held.end());
    withdraw();
  }
  void release(Resource r) { std::erase(own_.held, r); }

  // This agent's claims as they are now, under a new sequence number: what to broadcast.
  const Claims& issue() {
    ++own_.sequence;
    return own_;
  }

  // True when, by the claims known, this agent's request waits in a cycle (it waits for one
  // that waits ... for it: holding what the next requests, or requesting it first) and is the
  // youngest request of the cycle: the one to give way. Stale claims can show a cycle that
  // is gone, which costs a needless detour, never safety.
  bool should_give_way() const {
    if (!pending()) return false;
    const std::size_t n = known_.size();
    const auto claims_of = [&](std::size_t k) -> const Claims* { return k == own_.origin ? &own_ : known_[k] ? &*known_[k] : nullptr; };
    const auto younger = [](const Claims& a, const Claims& b) { return a.stamp > b.stamp || (a.stamp == b.stamp && a.origin > b.origin); };
    const auto waits_for = [&](std::size_t a, std::size_t b) {
      const Claims *p = claims_of(a), *q = claims_of(b);
      if (a == b || !p || !q || p->stamp == 0) return false;
      return overlap(q->held, p->requested) || (q->stamp != 0 && younger(*p, *q) && overlap(q->requested, p->requested));
    };
    // The agents on a cycle through this one: reached from it and reaching it.
    const auto reach = [&](bool forward) {
      std::vector<bool> seen(n, false);
      std::vector<std::size_t> stack{own_.origin};
      while (!stack.empty()) {
        const std::size_t a = stack.back();
        stack.pop_back();
        for (std::size_t b = 0; b < n; ++b)
          if (!seen[b] && (forward ? waits_for(a, b) : waits_for(b, a))) {
            seen[b] = true;
            stack.push_back(b);
          }
      }
      return seen;
    };
    const std::vector<bool> from = reach(true), to = reach(false);
    if (!from[own_.origin]) return false;
    for (std::size_t k = 0; k < n; ++k)
      if (from[k] && to[k] && younger(*claims_of(k), own_)) return false;
    return true;
  }

  bool holds(Resource r) const { return std::binary_search(own_.held.begin(), own_.held.end(), r); }
  bool pending() const { return own_.stamp != 0; }
  const std::vector<Resource>& held() const { return own_.held; }
  const std::vector<Resource>& requested() const { return own_.requested; }
  // The newest claims heard of each agent, by index (never this agent's own).
  const std::vector<std::optional<Claims>>& known() const { return known_; }

private:
  Claims own_;
  std::vector<std::optional<Claims>> known_;
};

}  // namespace ascari::traffic
