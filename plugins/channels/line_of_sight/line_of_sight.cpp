// line_of_sight: a message passes only if the straight line from sender to receiver crosses
// no obstacle of the world (OBSTACLES: polygon edges and walls). Touching an obstacle counts as
// crossing it. Agents without a position are not restricted. Put it after `range`: it then
// tests only the pairs within range.
//
// Parameters:
//   wall_loss  none  dB per wall crossed. Absent: a wall blocks (the filter excludes the pair).
//                    Given: nothing is blocked; each message to each receiver is attenuated by
//                    wall_loss times the walls its segment meets (each wall and each polygon
//                    edge counts once, so a path through a polygon's corner meets two edges),
//                    for a `radio` stage after this one to subtract from its received power.
// Example:
//   OBSTACLES:
//   - {wall: [[0, -5], [0, 5]]}
//   - {polygon: [[10, 0], [12, 0], [12, 2], [10, 2]]}
//   COMMUNICATION:
//   - plugin: range
//   - plugin: line_of_sight      # or, walls that weaken: {plugin: line_of_sight, wall_loss: 10}
//   - plugin: radio              # with wall_loss: after line_of_sight
//
// wall_loss can change during a run (a `schedule` stage's `set`), also to or from none.
//
// Cost: the walls are put once into a uniform grid (cells about the mean wall length, at
// most ~4 cells per wall); a pair tests only the walls of the cells its segment's bounding
// box covers, each wall once. A sender restricted to receivers within a few cells (after
// range) gathers the walls of those cells once for all its receivers.
#include <ascari/filter_module.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <vector>

namespace {

using ascari::AgentId;
using ascari::Wall;

// Orientation of c relative to the line a->b: > 0 left, < 0 right, 0 on it.
double cross(double ax, double ay, double bx, double by, double cx, double cy) { return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax); }

bool on_segment(double ax, double ay, double bx, double by, double px, double py) {
  return std::min(ax, bx) <= px && px <= std::max(ax, bx) && std::min(ay, by) <= py && py <= std::max(ay, by);
}

// Whether segment p1-p2 and wall q share a point (touching included).
bool segments_meet(double p1x, double p1y, double p2x, double p2y, const Wall& q) {
  const double d1 = cross(q.x1, q.y1, q.x2, q.y2, p1x, p1y), d2 = cross(q.x1, q.y1, q.x2, q.y2, p2x, p2y);
  const double d3 = cross(p1x, p1y, p2x, p2y, q.x1, q.y1), d4 = cross(p1x, p1y, p2x, p2y, q.x2, q.y2);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return true;
  return (d1 == 0 && on_segment(q.x1, q.y1, q.x2, q.y2, p1x, p1y)) || (d2 == 0 && on_segment(q.x1, q.y1, q.x2, q.y2, p2x, p2y)) ||
         (d3 == 0 && on_segment(p1x, p1y, p2x, p2y, q.x1, q.y1)) || (d4 == 0 && on_segment(p1x, p1y, p2x, p2y, q.x2, q.y2));
}

// A uniform grid of cells over the walls. A segment's cells are those its bounding box
// overlaps, clamped to the grid (outside it there is no wall); a wall is listed in its own.
class WallGrid {
public:
  // Where a point falls: its cell, clamped, and whether it lies below the grid's origin.
  struct Spot {
    std::uint32_t cx, cy;
    bool below_x, below_y;
  };
  // Cells [x0, x1] x [y0, y1]; none when x0 > x1.
  struct Cells {
    std::uint32_t x0 = 1, x1 = 0, y0 = 1, y1 = 0;
    bool overlap(const Cells& o) const { return x0 <= o.x1 && o.x0 <= x1 && y0 <= o.y1 && o.y0 <= y1; }
    std::size_t count() const { return x0 > x1 ? 0 : std::size_t{x1 - x0 + 1} * (y1 - y0 + 1); }
    void cover(const Spot& p) {
      if (x0 > x1) {
        *this = {p.cx, p.cx, p.cy, p.cy};
        return;
      }
      x0 = std::min(x0, p.cx), x1 = std::max(x1, p.cx), y0 = std::min(y0, p.cy), y1 = std::max(y1, p.cy);
    }
  };

  void build(std::span<const Wall> walls) {
    walls_.assign(walls.begin(), walls.end());
    if (walls_.empty()) return;
    x0_ = y0_ = std::numeric_limits<double>::infinity();
    double x1 = -x0_, y1 = -y0_, length = 0;
    for (const Wall& w : walls_) {
      x0_ = std::min({x0_, w.x1, w.x2});
      y0_ = std::min({y0_, w.y1, w.y2});
      x1 = std::max({x1, w.x1, w.x2});
      y1 = std::max({y1, w.y1, w.y2});
      length += std::hypot(w.x2 - w.x1, w.y2 - w.y1);
    }
    cell_ = std::max({length / static_cast<double>(walls_.size()), (x1 - x0_) / 1024, (y1 - y0_) / 1024, 1e-9});
    nx_ = static_cast<std::uint32_t>((x1 - x0_) / cell_) + 1;
    ny_ = static_cast<std::uint32_t>((y1 - y0_) / cell_) + 1;
    cells_.assign(std::size_t{nx_} * ny_, {});
    wall_cells_.clear();
    for (std::uint32_t k = 0; k < walls_.size(); ++k) {
      const Wall& w = walls_[k];
      wall_cells_.push_back(between(spot(w.x1, w.y1), spot(w.x2, w.y2)));
      for_cells(wall_cells_.back(), [&](std::size_t c) { cells_[c].push_back(k); });
    }
  }

  // A look-up's record of the walls it saw (so that a wall in several cells counts once), and
  // a gathered area's walls: one per thread that looks up at the same time.
  struct Probe {
    std::vector<std::uint64_t> seen;  // per wall: the last look-up or gathering that saw it
    std::uint64_t stamp = 0;
    std::vector<std::uint32_t> gathered;  // the walls of the last gathered area
  };
  Probe probe() const { return {std::vector<std::uint64_t>(walls_.size(), 0), 0, {}}; }

  // Cells are indexed by dividing by the cell size, for walls and segments alike: the map is
  // monotonic, so the cells of a segment's bounding box are those between its ends' cells.
  // floor(c) clamped to [0, n - 1], with truncation (the same for c > 0) instead of floor.
  Spot spot(double x, double y) const {
    const auto index = [&](double v, double origin, std::uint32_t n) {
      const double c = (v - origin) / cell_;
      return c >= n - 1 ? n - 1 : c > 0 ? static_cast<std::uint32_t>(c) : 0;
    };
    return {index(x, x0_, nx_), index(y, y0_, ny_), x < x0_, y < y0_};
  }
  static Cells between(const Spot& a, const Spot& b) {
    if ((a.below_x && b.below_x) || (a.below_y && b.below_y)) return {};
    return {std::min(a.cx, b.cx), std::max(a.cx, b.cx), std::min(a.cy, b.cy), std::max(a.cy, b.cy)};
  }

  // How many walls segment a-b meets, counting at most `enough`; b's spot is `to`. Tests the
  // walls of the segment's cells, each once.
  std::size_t meets(double ax, double ay, double bx, double by, const Spot& from, const Spot& to, Probe& probe,
                    std::size_t enough = std::numeric_limits<std::size_t>::max()) const {
    const std::uint64_t stamp = ++probe.stamp;
    std::size_t hits = 0;
    for_cells(between(from, to), [&](std::size_t c) {
      for (std::uint32_t k : cells_[c]) {
        if (hits >= enough || probe.seen[k] == stamp) continue;
        probe.seen[k] = stamp;
        hits += segments_meet(ax, ay, bx, by, walls_[k]);
      }
    });
    return hits;
  }

  // Gathers the walls of `area` once, for many segments within it (a sender's to its
  // receivers) to test with meets_gathered().
  void gather(const Cells& area, Probe& probe) const {
    const std::uint64_t stamp = ++probe.stamp;
    probe.gathered.clear();
    for_cells(area, [&](std::size_t c) {
      for (std::uint32_t k : cells_[c])
        if (probe.seen[k] != stamp) {
          probe.seen[k] = stamp;
          probe.gathered.push_back(k);
        }
    });
  }
  // Whether segment a-b, within the gathered area, meets a wall. The gathered walls it tests
  // are those whose cells overlap the segment's: the walls meets() would test, so the answer is
  // the same.
  bool meets_gathered(double ax, double ay, double bx, double by, const Spot& from, const Spot& to, const Probe& probe) const {
    const Cells cells = between(from, to);
    if (cells.count() == 0) return false;
    for (std::uint32_t k : probe.gathered)
      if (cells.overlap(wall_cells_[k]) && segments_meet(ax, ay, bx, by, walls_[k])) return true;
    return false;
  }

private:
  template <class Visit>
  void for_cells(const Cells& cells, Visit&& visit) const {
    if (cells.x0 > cells.x1) return;
    for (std::size_t cy = cells.y0; cy <= cells.y1; ++cy)
      for (std::size_t cx = cells.x0; cx <= cells.x1; ++cx) visit(cy * nx_ + cx);
  }

  std::vector<Wall> walls_;
  std::vector<Cells> wall_cells_;  // per wall: the cells it is listed in
  std::vector<std::vector<std::uint32_t>> cells_;
  double x0_ = 0, y0_ = 0, cell_ = 1;
  std::uint32_t nx_ = 0, ny_ = 0;
};

class LineOfSight : public ascari::FilterModule {
public:
  static ascari::PluginDescription describe() {
    return {"line_of_sight",
            "1.1",
            "Lets a message through only if the segment from sender to receiver crosses no obstacle (OBSTACLES); with "
            "wall_loss, attenuates it by that many dB per wall crossed instead, for a radio stage after it.",
            {{"wall_loss", "none", "dB per wall crossed instead of blocking (none: a wall blocks); put radio after line_of_sight"}}};
  }

  void init(const ascari::ChannelSetup& setup) override { change(setup.parameters); }
  // wall_loss: a number, or none (the default, also written out) for walls that block.
  void change(const ascari::Parameters& changed) override {
    const ascari::Value* v = changed.find("wall_loss");
    if (!v) return;
    const bool none = v->is_scalar() && !v->is_number() && v->as_string() == "none";
    wall_loss_ = none ? std::nullopt : std::optional<double>(changed.number_in("wall_loss", 0.0, 0.0, 1e6));
  }

  // Builds the wall grid at the first step (obstacles are static); the senders' rows are
  // updateRows()'.
  void updateFilter(const ascari::AgentStates& states, ascari::FilterTable& /*table*/) override {
    positions_ = states.positions;
    blocking_ = false;
    if (states.walls.empty()) return;
    if (!built_) {
      grid_.build(states.walls);
      built_ = true;
    }
    while (workers_.size() < std::max(1u, states.workers)) workers_.push_back({grid_.probe(), {}, {}});
    blocking_ = !wall_loss_;  // else walls weaken messages in forward(), they block none
  }

  // A sender's row reads the grid and the states, and writes the worker's own probe and lists.
  bool rows_per_sender() const override { return true; }
  void updateRows(const ascari::AgentStates& states, std::span<const AgentId> senders, unsigned worker,
                  ascari::FilterTable& table) override {
    if (!blocking_) return;
    const std::span<const ascari::Position> positions = states.positions;
    Worker& w = workers_[worker];
    for (AgentId s : senders) {
      if (!placed(s)) continue;
      const double sx = positions[s].x, sy = positions[s].y;
      const WallGrid::Spot from = grid_.spot(sx, sy);
      if (table.hears_everyone(s)) {
        w.visible.clear();
        for (AgentId r = 0; r < positions.size(); ++r)
          if (r == s || !placed(r) ||
              !grid_.meets(sx, sy, positions[r].x, positions[r].y, from, grid_.spot(positions[r].x, positions[r].y), w.probe, 1))
            w.visible.push_back(r);
        if (w.visible.size() < positions.size()) table.restrict_to(s, w.visible);
        continue;
      }
      // A restricted sender's receivers are usually near it (after range): the walls of the
      // few cells around them are gathered once for all of them.
      const std::span<const AgentId> receivers = table.receivers(s);
      WallGrid::Cells area;
      area.cover(from);
      w.placed_receivers.clear();
      for (AgentId r : receivers)
        if (r != s && placed(r)) {
          w.placed_receivers.push_back({r, grid_.spot(positions[r].x, positions[r].y)});
          area.cover(w.placed_receivers.back().spot);
        }
      const bool gather = area.count() <= gathered_cells;
      if (gather) grid_.gather(area, w.probe);
      w.visible.clear();
      auto next = w.placed_receivers.begin();
      for (AgentId r : receivers) {
        if (next != w.placed_receivers.end() && next->id == r) {
          const double rx = positions[r].x, ry = positions[r].y;
          const WallGrid::Spot& to = (next++)->spot;
          if (gather ? grid_.meets_gathered(sx, sy, rx, ry, from, to, w.probe) : grid_.meets(sx, sy, rx, ry, from, to, w.probe, 1) > 0)
            continue;
        }
        w.visible.push_back(r);
      }
      if (w.visible.size() < receivers.size()) table.restrict_to(s, w.visible);
    }
  }

  // Blocking walls are found in updateRows(); forward() then does nothing. Weakening ones are
  // counted in forward() with the first worker's probe, which is shared.
  bool concurrent_senders() const override { return !wall_loss_; }
  void forward(const ascari::MessageInfo& message, AgentId receiver, ascari::Verdict& verdict) override {
    if (!wall_loss_ || !built_ || message.sender >= positions_.size() || receiver >= positions_.size()) return;
    if (!placed(message.sender) || !placed(receiver)) return;
    const ascari::Position &s = positions_[message.sender], &r = positions_[receiver];
    if (const std::size_t walls = grid_.meets(s.x, s.y, r.x, r.y, grid_.spot(s.x, s.y), grid_.spot(r.x, r.y), workers_[0].probe))
      verdict.attenuate(*wall_loss_ * static_cast<double>(walls));
  }

private:
  // Beyond this many cells around a sender and its receivers, each pair looks up its own.
  static constexpr std::size_t gathered_cells = 16;

  bool placed(AgentId a) const { return std::isfinite(positions_[a].x) && std::isfinite(positions_[a].y); }

  WallGrid grid_;
  bool built_ = false;
  std::optional<double> wall_loss_;  // dB per wall; none: walls block
  bool blocking_ = false;  // this step: walls block (there are some, and no wall_loss)
  std::span<const ascari::Position> positions_;
  struct PlacedReceiver {
    AgentId id;
    WallGrid::Spot spot;
  };
  // What one thread's rows write, on a cache line of its own: workers writing next to each
  // other would slow each other down.
  struct alignas(64) Worker {
    WallGrid::Probe probe;
    std::vector<AgentId> visible;
    std::vector<PlacedReceiver> placed_receivers;  // of the sender at hand, in its row's order
  };
  std::vector<Worker> workers_;  // one per worker of updateRows(); the first also forward()'s
};

}  // namespace

ASCARI_PLUGIN(LineOfSight)
