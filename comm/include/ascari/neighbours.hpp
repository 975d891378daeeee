// What each neighbour said last: the newest message of every sender heard, for control laws
// that act on their neighbours' latest states (consensus, rendezvous, flocking, avoidance).
#pragma once

#include <ascari/transceiver.hpp>

#include <algorithm>
#include <cstdint>
#include <vector>

namespace ascari {

template <class T>
class Neighbours {
public:
  struct Entry {
    std::uint32_t id;  // the sender's agent id
    T data;
    double sent_at;
  };

  // Takes what the receiver (or transceiver) has: hear() for each message, decoded one by one
  // (Receiver::receive(on_message)), the faster with thousands of agents.
  void receive_from(Receiver<T>& receiver) {
    receiver.receive([this](const Message<T>& m) { hear(m); });
  }
  // Keeps, for each sender, its newest message (by sending time) among those heard so far.
  void hear(const Message<T>& m) {
    const auto it = std::find_if(entries_.begin(), entries_.end(), [&](const Entry& e) { return e.id == m.sender_id; });
    if (it == entries_.end()) {
      entries_.push_back({m.sender_id, m.data, m.sent_at});
    } else if (m.sent_at >= it->sent_at) {
      it->data = m.data;
      it->sent_at = m.sent_at;
    }
  }
  void hear(const std::vector<Message<T>>& messages) {
    for (const Message<T>& m : messages) hear(m);
  }
  // Drops what was sent more than `memory` seconds before `now`.
  void forget_older_than(double now, double memory) {
    std::erase_if(entries_, [&](const Entry& e) { return now - e.sent_at > memory; });
  }
  void clear() { entries_.clear(); }
  // Room for a few now, next to the rest of the control law in memory.
  void reserve(std::size_t n) { entries_.reserve(n); }

  bool empty() const { return entries_.empty(); }
  std::size_t size() const { return entries_.size(); }
  typename std::vector<Entry>::const_iterator begin() const { return entries_.begin(); }
  typename std::vector<Entry>::const_iterator end() const { return entries_.end(); }

private:
  std::vector<Entry> entries_;  // a handful: a vector beats a map
};

}  // namespace ascari
