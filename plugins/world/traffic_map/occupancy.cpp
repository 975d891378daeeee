#include "occupancy.hpp"

#include <algorithm>
#include <cmath>

namespace ascari::traffic {

namespace {

double distance_to_segment(double x, double y, const MapNode& a, const MapNode& b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double along = std::clamp(((x - a.x) * dx + (y - a.y) * dy) / (dx * dx + dy * dy), 0.0, 1.0);
  return std::hypot(x - (a.x + along * dx), y - (a.y + along * dy));
}

// Cell indices stay within this (in absolute value): the cell side grows with the map's extent.
constexpr double max_cell_index = 1 << 20;

}  // namespace

Locator::Locator(const TrafficMap& map, double lane) : map_(&map), lane_(lane) {
  // Cells about half a typical arc wide: a cell then lists a node or two and the arcs at them.
  std::vector<double> lengths;
  double extent = 0;
  for (const MapArc& arc : map.arcs()) lengths.push_back(arc.length);
  for (const MapNode& n : map.nodes()) extent = std::max({extent, std::abs(n.x), std::abs(n.y)});
  double median = 0;
  if (!lengths.empty()) {
    std::nth_element(lengths.begin(), lengths.begin() + static_cast<std::ptrdiff_t>(lengths.size() / 2), lengths.end());
    median = lengths[lengths.size() / 2];
  }
  const double reach = std::max(map.radius(), lane);  // how far from its node or segment a resource holds points
  cell_ = std::max({2 * reach, median / 2, (extent + reach) / (max_cell_index / 2)});

  const auto add = [&](Resource r, double x0, double y0, double x1, double y1, auto&& touches) {
    const double i0 = std::floor(x0 / cell_), i1 = std::floor(x1 / cell_), j0 = std::floor(y0 / cell_), j1 = std::floor(y1 / cell_);
    for (double i = i0; i <= i1; ++i)
      for (double j = j0; j <= j1; ++j)
        if (touches((i + 0.5) * cell_, (j + 0.5) * cell_)) cells_[*key((i + 0.5) * cell_, (j + 0.5) * cell_)].push_back(r);
  };
  const double r = map.radius(), half_diagonal = cell_ * std::sqrt(0.5);
  for (std::size_t k = 0; k < map.nodes().size(); ++k) {
    const MapNode& n = map.nodes()[k];
    add(map.node_resource(k), n.x - r, n.y - r, n.x + r, n.y + r, [](double, double) { return true; });
  }
  for (std::size_t k = 0; k < map.arcs().size(); ++k) {
    const MapNode &a = map.nodes()[map.arcs()[k].a], &b = map.nodes()[map.arcs()[k].b];
    // Every cell with a point within `lane` of the segment: its centre is within lane + half
    // a diagonal of it.
    add(map.arc_resource(k), std::min(a.x, b.x) - lane, std::min(a.y, b.y) - lane, std::max(a.x, b.x) + lane, std::max(a.y, b.y) + lane,
        [&](double cx, double cy) { return distance_to_segment(cx, cy, a, b) <= lane + half_diagonal; });
  }
}

std::optional<std::uint64_t> Locator::key(double x, double y) const {
  const double i = std::floor(x / cell_), j = std::floor(y / cell_);
  if (!(std::abs(i) <= max_cell_index && std::abs(j) <= max_cell_index)) return std::nullopt;  // far away, or NaN
  const auto u = static_cast<std::uint32_t>(static_cast<std::int32_t>(i)), v = static_cast<std::uint32_t>(static_cast<std::int32_t>(j));
  return (static_cast<std::uint64_t>(u) << 32) | v;
}

const std::vector<Resource>* Locator::cell(double x, double y) const {
  const std::optional<std::uint64_t> k = key(x, y);
  if (!k) return nullptr;
  const auto it = cells_.find(*k);
  return it == cells_.end() ? nullptr : &it->second;
}

std::optional<Resource> Locator::locate(double x, double y) const {
  const std::vector<Resource>* candidates = cell(x, y);
  if (!candidates) return std::nullopt;
  const std::size_t nodes = map_->nodes().size();
  std::optional<Resource> best;
  double best_distance = lane_;
  for (const Resource r : *candidates) {
    if (r < nodes) {
      const MapNode& n = map_->nodes()[r];
      if (std::hypot(x - n.x, y - n.y) < map_->radius()) return r;
      continue;
    }
    const MapArc& arc = map_->arcs()[r - nodes];
    const double d = distance_to_segment(x, y, map_->nodes()[arc.a], map_->nodes()[arc.b]);
    if (d < best_distance) {
      best_distance = d;
      best = r;
    }
  }
  return best;
}

Occupancy::Occupancy(const TrafficMap& map, double lane, std::size_t robots, double period)
    : map_(&map), locator_(map, lane), occupied_(robots), last_node_(robots), period_(period) {
  occupants_.reserve(robots);
}

void Occupancy::reset() {
  std::fill(occupied_.begin(), occupied_.end(), std::nullopt);
  std::fill(last_node_.begin(), last_node_.end(), std::nullopt);
  sampled_ = false;
  conflict_samples_ = off_map_samples_ = 0;
  contacts_.clear();
  contacts_before_.clear();
  totals_ = {};
}

void Occupancy::update(std::span<const Point> positions) {
  occupants_.clear();
  for (std::size_t k = 0; k < occupied_.size(); ++k) {
    const std::optional<Resource> on = occupied_[k] = locator_.locate(positions[k].x, positions[k].y);
    if (!on) {
      ++off_map_samples_;
      continue;
    }
    occupants_.emplace_back(*on, static_cast<std::uint32_t>(k));
    if (*on >= map_->nodes().size()) continue;
    // The node a robot starts on is no visit; one it reaches from elsewhere is.
    if (sampled_ && last_node_[k] != *on) ++totals_.nodes_visited;
    last_node_[k] = *on;
  }
  sampled_ = true;

  // Robots sorted by resource: every pair within a run of equal resources is in conflict, and
  // the contacts come out sorted.
  std::sort(occupants_.begin(), occupants_.end());
  contacts_before_.swap(contacts_);
  contacts_.clear();
  for (std::size_t begin = 0, end = 0; begin < occupants_.size(); begin = end) {
    while (end < occupants_.size() && occupants_[end].first == occupants_[begin].first) ++end;
    for (std::size_t i = begin; i < end; ++i)
      for (std::size_t j = i + 1; j < end; ++j) contacts_.push_back({occupants_[i].first, occupants_[i].second, occupants_[j].second});
  }
  for (const Contact& c : contacts_)
    if (!std::binary_search(contacts_before_.begin(), contacts_before_.end(), c)) ++totals_.conflicts;
  conflict_samples_ += contacts_.size();
  totals_.conflict_time = period_ * static_cast<double>(conflict_samples_);
  totals_.off_map = period_ * static_cast<double>(off_map_samples_);
}

}  // namespace ascari::traffic
