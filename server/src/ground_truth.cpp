#include "ground_truth.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ascari {

namespace {
constexpr std::int64_t no_position = std::numeric_limits<std::int64_t>::max();  // NaN x or y: sorted last, never paired
constexpr double narrowest_strip = 1e-6;  // metres: any search distance works with a wider strip

std::size_t state_index(const std::vector<std::string>& names, const char* name) {
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? names.size() : static_cast<std::size_t>(it - names.begin());
}

bool before(const auto& a, const auto& b) { return a.strip < b.strip || (a.strip == b.strip && a.y < b.y); }
}  // namespace

GroundTruth::GroundTruth(const StateDatabase& database, std::optional<double> collision_distance) {
  stats_.collision_distance = collision_distance;
  for (std::size_t i = 0; i < database.size(); ++i) {
    const std::vector<std::string>& names = database.state_names(i);
    const std::size_t x = state_index(names, "x"), y = state_index(names, "y");
    if (x == names.size() || y == names.size()) continue;
    const std::size_t offset = database.agent(i).state_offset;
    entries_.push_back({0, 0, 0, static_cast<std::uint32_t>(tracked_.size()), static_cast<std::uint32_t>(offset + x),
                        static_cast<std::uint32_t>(offset + y)});
    tracked_.push_back(static_cast<std::uint32_t>(i));
  }
}

void GroundTruth::assign_strips(const StateDatabase& database, std::size_t begin, std::size_t end) {
  const std::span<const double> states = database.all_states();
  const double per_metre = 1 / strip_width_;
  // The entries are in the order of the strips, the states in the agents': each agent's
  // position is asked for some entries ahead, so that with thousands of agents the misses
  // overlap.
  constexpr std::size_t ahead = 8;
  for (std::size_t k = begin; k < end; ++k) {
    if (k + ahead < end) __builtin_prefetch(&states[entries_[k + ahead].x_at]);
    Entry& e = entries_[k];
    e.x = states[e.x_at];
    e.y = states[e.y_at];
    const double strip = std::floor(e.x * per_metre);
    e.strip = std::isnan(e.y) || !(std::abs(strip) < 9e18) ? no_position : static_cast<std::int64_t>(strip);
  }
}

template <class Visit>
void GroundTruth::for_each_close_pair(double distance, std::size_t first, std::size_t last, Visit&& visit) const {
  const double limit = distance * distance;
  const std::size_t n = entries_.size();
  const auto group_end = [&](std::size_t begin) {
    std::size_t end = begin;
    while (end < n && entries_[end].strip == entries_[begin].strip) ++end;
    return end;
  };
  // This strip's end; the next strip's first candidate and end. From `first`, which may be
  // inside a strip, as if a strip began there: the rest of it is all that a pair may reach.
  std::size_t end = first, next = first, next_end = first;
  for (std::size_t k = first; k < last && entries_[k].strip != no_position; ++k) {
    const Entry& a = entries_[k];
    if (k == end) {  // a strip begins (or the block): find the next one, if it is the neighbour
      end = group_end(k);
      next = end;
      next_end = end < n && entries_[end].strip == a.strip + 1 ? group_end(end) : end;
    }
    const auto consider = [&](const Entry& b) {
      const double dx = b.x - a.x, dy = b.y - a.y;
      const double d2 = dx * dx + dy * dy;
      if (d2 <= limit) visit(a, b, d2);
    };
    for (std::size_t j = k + 1; j < end && entries_[j].y - a.y <= distance; ++j) consider(entries_[j]);
    while (next < next_end && entries_[next].y < a.y - distance) ++next;  // a.y only grows within a strip
    for (std::size_t j = next; j < next_end && entries_[j].y <= a.y + distance; ++j) consider(entries_[j]);
  }
}

void GroundTruth::scan(Block& block, double search, double contact, std::size_t begin, std::size_t end) const {
  block.best2 = stats_.min_distance * stats_.min_distance;
  block.contacts.clear();
  const Entry* const first = entries_.data();
  for_each_close_pair(search, begin, end, [&](const Entry& a, const Entry& b, double d2) {
    if (d2 < block.best2) {
      block.best2 = d2;
      block.closest[0] = static_cast<std::size_t>(&a - first);
      block.closest[1] = static_cast<std::size_t>(&b - first);
    }
    if (d2 < contact * contact) {
      const std::uint32_t i = tracked_[a.agent], j = tracked_[b.agent];
      block.contacts.emplace_back(std::min(i, j), std::max(i, j));
    }
  });
}

void GroundTruth::update(const StateDatabase& database, const WorkerPool::Spread& spread) {
  sort_positions(database, spread);
  look_at_pairs(database, spread);
}

void GroundTruth::sort_positions(const StateDatabase& database, const WorkerPool::Spread& spread) {
  if (entries_.size() < 2) return;
  const double contact = stats_.collision_distance.value_or(0);
  double search = std::max(contact, stats_.min_distance);
  if (std::isinf(search)) {
    // Any pair's distance bounds the smallest one: start from entries next to each other, at the
    // first update the agents next to each other in the config, often next to each other in the
    // world too (later, every position was NaN so far, and any order will do).
    const std::span<const double> s = database.all_states();
    for (std::size_t k = 0; k + 1 < entries_.size(); ++k) {
      const Entry& a = entries_[k];
      const Entry& b = entries_[k + 1];
      const double d = std::hypot(s[a.x_at] - s[b.x_at], s[a.y_at] - s[b.y_at]);
      if (d < search) search = std::max(d, contact);
    }
    if (std::isinf(search)) search = 1;  // every position NaN: any width will do
  }
  // The strips stay as they are until the search distance has halved: agents then keep their
  // order from step to step nearly, and an insertion sort restores it in about one pass.
  const bool restrip = strip_width_ == 0 || search < strip_width_ / 2;
  if (restrip) strip_width_ = std::max(search, narrowest_strip);
  const std::size_t n = entries_.size();
  spread(n, [&](unsigned, std::size_t begin, std::size_t end) { assign_strips(database, begin, end); });
  if (restrip) {
    std::sort(entries_.begin(), entries_.end(), [](const Entry& a, const Entry& b) { return before(a, b); });
  } else {
    for (std::size_t k = 1; k < n; ++k)
      for (std::size_t j = k; j > 0 && before(entries_[j], entries_[j - 1]); --j) std::swap(entries_[j], entries_[j - 1]);
  }
  search_ = search;
}

void GroundTruth::look_at_pairs(const StateDatabase& database, const WorkerPool::Spread& spread) {
  if (entries_.size() < 2) return;
  const double search = search_, contact = stats_.collision_distance.value_or(0);
  const std::size_t n = entries_.size();

  // In blocks of entries, in a fixed number whatever the threads, then taken in order: the
  // closest pair is the first closest one a one-thread scan meets.
  constexpr std::size_t blocks = 32;
  blocks_.resize(blocks);
  spread(blocks, [&](unsigned, std::size_t begin, std::size_t end) {
    for (std::size_t b = begin; b < end; ++b) scan(blocks_[b], search, contact, n * b / blocks, n * (b + 1) / blocks);
  });
  double best2 = stats_.min_distance * stats_.min_distance;
  const Block* closest = nullptr;
  contacts_before_.swap(contacts_);
  contacts_.clear();
  for (const Block& b : blocks_) {
    if (b.best2 < best2) {
      best2 = b.best2;
      closest = &b;
    }
    contacts_.insert(contacts_.end(), b.contacts.begin(), b.contacts.end());
  }
  if (closest) {
    stats_.min_distance = std::sqrt(best2);
    stats_.min_distance_time = database.time();
    const std::uint32_t i = tracked_[entries_[closest->closest[0]].agent], j = tracked_[entries_[closest->closest[1]].agent];
    stats_.min_distance_pair[0] = database.agent(std::min(i, j)).name;
    stats_.min_distance_pair[1] = database.agent(std::max(i, j)).name;
  }
  std::sort(contacts_.begin(), contacts_.end());
  for (const auto& pair : contacts_)
    if (!std::binary_search(contacts_before_.begin(), contacts_before_.end(), pair)) {
      ++stats_.collisions;
      if (stats_.first_collision_time < 0) stats_.first_collision_time = database.time();
    }
}

}  // namespace ascari
