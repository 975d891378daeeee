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
// Cost: the walls are put once into a uniform grid (cells about the mean wall length, at
// most ~4 cells per wall); a pair tests only the walls of the cells its segment's bounding
// box covers, each wall once.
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

class WallGrid {
public:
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
    nx_ = static_cast<std::size_t>((x1 - x0_) / cell_) + 1;
    ny_ = static_cast<std::size_t>((y1 - y0_) / cell_) + 1;
    cells_.assign(nx_ * ny_, {});
    for (std::uint32_t k = 0; k < walls_.size(); ++k) {
      const Wall& w = walls_[k];
      for_cells(w.x1, w.y1, w.x2, w.y2, [&](std::size_t c) { cells_[c].push_back(k); });
    }
    seen_.assign(walls_.size(), 0);
  }

  bool blocked(double ax, double ay, double bx, double by) { return meets(ax, ay, bx, by, 1) > 0; }

  // How many walls segment a-b meets, counting at most `enough`.
  std::size_t meets(double ax, double ay, double bx, double by, std::size_t enough = std::numeric_limits<std::size_t>::max()) {
    if (walls_.empty()) return 0;
    ++stamp_;
    std::size_t hits = 0;
    for_cells(ax, ay, bx, by, [&](std::size_t c) {
      for (std::uint32_t k : cells_[c]) {
        if (hits >= enough || seen_[k] == stamp_) continue;
        seen_[k] = stamp_;
        hits += segments_meet(ax, ay, bx, by, walls_[k]);
      }
    });
    return hits;
  }

private:
  // Every cell the bounding box of a-b overlaps (clamped to the grid: outside it, no wall).
  template <class Visit>
  void for_cells(double ax, double ay, double bx, double by, Visit&& visit) const {
    const auto index = [&](double v, double origin, std::size_t n) {
      const double c = std::floor((v - origin) / cell_);
      return static_cast<std::size_t>(std::clamp(c, 0.0, static_cast<double>(n - 1)));
    };
    if (std::max(ax, bx) < x0_ || std::max(ay, by) < y0_) return;
    const std::size_t cx0 = index(std::min(ax, bx), x0_, nx_), cx1 = index(std::max(ax, bx), x0_, nx_);
    const std::size_t cy0 = index(std::min(ay, by), y0_, ny_), cy1 = index(std::max(ay, by), y0_, ny_);
    for (std::size_t cy = cy0; cy <= cy1; ++cy)
      for (std::size_t cx = cx0; cx <= cx1; ++cx) visit(cy * nx_ + cx);
  }

  std::vector<Wall> walls_;
  std::vector<std::vector<std::uint32_t>> cells_;
  std::vector<std::uint64_t> seen_;  // per wall: the look-up that tested it last
  std::uint64_t stamp_ = 0;
  double x0_ = 0, y0_ = 0, cell_ = 1;
  std::size_t nx_ = 0, ny_ = 0;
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

  void init(const ascari::ChannelSetup& setup) override {
    const ascari::Value* v = setup.parameters.find("wall_loss");
    const bool none = v && v->is_scalar() && !v->is_number() && v->as_string() == "none";  // the default, written out
    if (v && !none) wall_loss_ = setup.parameters.number_in("wall_loss", 0.0, 0.0, 1e6);
  }

  void updateFilter(const ascari::AgentStates& states, ascari::FilterTable& table) override {
    agents_ = states.agents;
    if (states.walls.empty()) return;
    if (!built_) {
      grid_.build(states.walls);  // obstacles are static
      built_ = true;
    }
    if (wall_loss_) return;  // walls weaken messages in forward(), they block none
    const std::span<const ascari::AgentView> agents = states.agents;
    const auto placed = [&](AgentId a) { return std::isfinite(agents[a].x) && std::isfinite(agents[a].y); };
    for (AgentId s : states.senders) {
      if (!placed(s)) continue;
      const double sx = agents[s].x, sy = agents[s].y;
      const auto visible = [&](AgentId r) { return r == s || !placed(r) || !grid_.blocked(sx, sy, agents[r].x, agents[r].y); };
      if (table.hears_everyone(s)) {
        visible_.clear();
        for (AgentId r = 0; r < agents.size(); ++r)
          if (visible(r)) visible_.push_back(r);
        if (visible_.size() < agents.size()) table.restrict_to(s, visible_);
      } else {
        table.keep_if(s, visible);
      }
    }
  }

  void forward(const ascari::MessageInfo& message, AgentId receiver, ascari::Verdict& verdict) override {
    if (!wall_loss_ || !built_ || message.sender >= agents_.size() || receiver >= agents_.size()) return;
    const ascari::AgentView &s = agents_[message.sender], &r = agents_[receiver];
    if (!(std::isfinite(s.x) && std::isfinite(s.y) && std::isfinite(r.x) && std::isfinite(r.y))) return;
    if (const std::size_t walls = grid_.meets(s.x, s.y, r.x, r.y)) verdict.attenuate(*wall_loss_ * static_cast<double>(walls));
  }

private:
  WallGrid grid_;
  bool built_ = false;
  std::optional<double> wall_loss_;  // dB per wall; none: walls block
  std::span<const ascari::AgentView> agents_;
  std::vector<AgentId> visible_;
};

}  // namespace

ASCARI_PLUGIN(LineOfSight)
