// What really happened between the agents, from the true states in the database and not from
// what any agent believes: the smallest distance between two agents over the run, and
// collisions (pairs whose centres come closer than COLLISION_DISTANCE, counted once per
// contact: a pair that stays in contact is one collision). Agents without states x and y are
// left out.
#pragma once

#include "state_database.hpp"
#include "worker_pool.hpp"

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace ascari {

struct GroundTruthStats {
  double min_distance = std::numeric_limits<double>::infinity();  // infinite: fewer than two agents
  double min_distance_time = 0;
  std::string min_distance_pair[2];
  std::optional<double> collision_distance;
  std::uint64_t collisions = 0;
  double first_collision_time = -1;  // -1: none
};

class GroundTruth {
public:
  GroundTruth(const StateDatabase& database, std::optional<double> collision_distance);
  // After each step, on the states at its end; the positions read and the pairs looked at
  // spread over the threads, with the same result as on one.
  void update(const StateDatabase& database, const WorkerPool::Spread& spread = WorkerPool::Spread::alone());
  // update() in two halves, one after the other on the same states, for a thread that has
  // something else to do in between: the positions sorted, then the pairs looked at.
  void sort_positions(const StateDatabase& database, const WorkerPool::Spread& spread = WorkerPool::Spread::alone());
  void look_at_pairs(const StateDatabase& database, const WorkerPool::Spread& spread = WorkerPool::Spread::alone());
  const GroundTruthStats& stats() const { return stats_; }

private:
  // Pairs closer than the search distance are in the same strip of the plane (x cut every
  // strip_width_) or in neighbouring ones: agents are kept sorted by strip, then y.
  struct Entry {
    std::int64_t strip;
    double x, y;
    std::uint32_t agent;       // index into tracked_
    std::uint32_t x_at, y_at;  // its x and y in all_states(): read in the entries' order, with no look elsewhere
  };
  // What the pairs of one block of entries gave: the squared distance of its closest pair and
  // the pair (entries' indices; set only when closer than the closest so far), and those in
  // contact.
  struct Block {
    double best2 = 0;
    std::size_t closest[2] = {0, 0};
    std::vector<std::pair<std::uint32_t, std::uint32_t>> contacts;
  };
  void assign_strips(const StateDatabase& database, std::size_t begin, std::size_t end);
  // Pairs (a, b) within `distance` whose a is among the entries [begin, end), in the order a
  // one-thread scan meets them.
  template <class Visit>
  void for_each_close_pair(double distance, std::size_t begin, std::size_t end, Visit&& visit) const;
  void scan(Block& block, double search, double contact, std::size_t begin, std::size_t end) const;

  std::vector<std::uint32_t> tracked_;                      // agent indices with x and y
  std::vector<Entry> entries_;                              // by (strip, y), kept sorted step to step
  double strip_width_ = 0;                                  // 0: not chosen yet
  double search_ = 0;                                       // sort_positions()' search distance, for look_at_pairs()
  std::vector<std::pair<std::uint32_t, std::uint32_t>> contacts_, contacts_before_;  // sorted pairs (a < b)
  std::vector<Block> blocks_;  // the scan's, in the entries' order
  GroundTruthStats stats_;
};

}  // namespace ascari
