// The ground truth of traffic control, from where the robots really are: which node or arc of
// the MAP each one occupies, and what that adds up to over a run. The logic of the traffic_map
// world plugin (traffic_map.cpp is its shell), apart from the simulator.
//
// A robot occupies the node whose disc (MAP radius) holds it; off every node, the arc whose
// segment is nearest, if within `lane` m; else it is off the map. Node discs never overlap
// (TrafficMap checks it), so a robot is on one node at most.
#pragma once

#include "traffic/traffic_map.hpp"

#include <ascari/drawing.hpp>

#include <compare>
#include <cstdint>
#include <optional>
#include <span>
#include <unordered_map>
#include <vector>

namespace ascari::traffic {

// Finds the resource under a point. The plane is cut into square cells, each listing the
// nodes and arcs that may hold a point of it, so that a lookup looks at a few of them however
// large the map.
class Locator {
public:
  Locator(const TrafficMap& map, double lane);

  // The node or arc at (x, y); none off the map (and for a NaN position).
  std::optional<Resource> locate(double x, double y) const;
  double lane() const { return lane_; }

private:
  const std::vector<Resource>* cell(double x, double y) const;
  std::optional<std::uint64_t> key(double x, double y) const;

  const TrafficMap* map_;
  double lane_;
  double cell_ = 1;  // m, the side of a cell
  std::unordered_map<std::uint64_t, std::vector<Resource>> cells_;
};

// Two robots (indices into the positions given to update, a < b) on one resource.
struct Contact {
  Resource resource = 0;
  std::uint32_t a = 0, b = 0;
  auto operator<=>(const Contact&) const = default;
};

// What the run added up to so far.
struct OccupancyTotals {
  std::uint64_t conflicts = 0;      // contacts begun: a pair that stays on one resource is one conflict
  double conflict_time = 0;         // s, summed over pairs in conflict
  double off_map = 0;               // s, summed over robots off every node and lane
  std::uint64_t nodes_visited = 0;  // arrivals at a node other than the last one the robot was on
};

// Samples the robots' positions, one call per control step, each sample standing for `period`
// seconds.
class Occupancy {
public:
  Occupancy(const TrafficMap& map, double lane, std::size_t robots, double period);

  void update(std::span<const Point> positions);
  void reset();

  // Per robot, what it occupies at the last sample.
  const std::vector<std::optional<Resource>>& occupied() const { return occupied_; }
  // The pairs in conflict at the last sample, sorted.
  const std::vector<Contact>& contacts() const { return contacts_; }
  const OccupancyTotals& totals() const { return totals_; }
  const Locator& locator() const { return locator_; }

private:
  const TrafficMap* map_;
  Locator locator_;
  std::vector<std::optional<Resource>> occupied_;
  std::vector<std::optional<std::size_t>> last_node_;  // per robot, the last node it was on
  double period_;
  bool sampled_ = false;
  std::uint64_t conflict_samples_ = 0, off_map_samples_ = 0;  // (sample, pair), (sample, robot): times counted, not summed
  std::vector<std::pair<Resource, std::uint32_t>> occupants_;  // (resource, robot), sorted
  std::vector<Contact> contacts_, contacts_before_;
  OccupancyTotals totals_;
};

}  // namespace ascari::traffic
