// What a viewer shows, apart from how: the world, its latest state, the trail behind each
// agent, the recent message flashes, the links between agents that can hear each other, and
// the drawings the control laws publish. Live snapshots and replayed record frames both come
// in through update().
#pragma once

#include "observer_format.hpp"

#include <chrono>
#include <cstdint>
#include <deque>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace ascari::viewer {

// The wall clock that dates and ages message flashes, in seconds.
inline double wall_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Pose {
  double x = 0, y = 0;
  std::optional<double> theta;  // when the behaviour has a state `theta`
};

struct Extent {
  double xmin = 0, ymin = 0, xmax = 0, ymax = 0;
};

// Who can hear whom (`a_hears_b` when a receives what b sends, and the other way round): from
// the server's filter table when the snapshot has it — every updateFilter() stage counted, walls
// and scheduled cuts too — else, in a replay, by the channel's `range` rule
// (docs/communication.md) on the areas.
struct Link {
  std::uint32_t a = 0, b = 0;
  bool a_hears_b = false, b_hears_a = false;
};

struct Flash {
  observer::Event::Kind kind = observer::Event::Kind::delivered;
  std::uint32_t sender = 0, receiver = 0;
  double born = 0;  // wall seconds, the clock passed to update()
};

class Scene {
public:
  double trail_seconds = 10;  // simulated seconds of trail behind each agent
  double flash_seconds = 0.6; // wall seconds a message flash stays visible
  std::size_t max_flashes = 3000;

  // A new world: everything else is forgotten. Throws ProtocolError when it contradicts itself.
  void set_world(observer::World world);
  bool has_world() const { return !world_.agents.empty() || !world_.behaviors.empty(); }
  const observer::World& world() const { return world_; }

  // A new state at `step`; `now` (wall seconds) dates the flashes of its message events.
  // Throws ProtocolError when the snapshot does not fit the world.
  void update(const observer::Snapshot& snapshot, std::uint64_t step, double now);
  void set_drawings(observer::DrawingSet drawings);
  void clear_trails();
  // Drops the flashes older than flash_seconds.
  void expire_flashes(double now);

  bool has_state() const { return has_state_; }
  std::uint64_t step() const { return step_; }
  const observer::Snapshot& snapshot() const { return snapshot_; }
  std::span<const double> state(std::size_t agent) const;
  std::span<const double> command(std::size_t agent) const;
  std::optional<Pose> pose(std::size_t agent) const;  // none without finite x and y
  const std::deque<Point>& trail(std::size_t agent) const { return trails_[agent].points; }
  const std::deque<Flash>& flashes() const { return flashes_; }
  const observer::DrawingSet& drawings() const { return drawings_; }
  // Every drawing layer name, in order of first appearance (for the layer toggles).
  const std::vector<std::string>& drawing_layers() const { return drawing_layers_; }
  std::vector<Link> links() const;
  // The BOUNDS of the world if it has them, else the box around every position seen.
  std::optional<Extent> extent() const;
  // The agent drawn nearest to (x, y), within `radius` metres.
  std::optional<std::size_t> agent_at(double x, double y, double radius) const;
  const std::string& link_rule() const { return link_rule_; }  // "" when the chain has no range stage

private:
  struct Trail {
    std::deque<Point> points;
    std::deque<double> times;
  };
  struct Axes {
    int x = -1, y = -1, theta = -1;
  };

  observer::World world_;
  std::vector<std::size_t> state_at_, command_at_;
  std::vector<Axes> axes_;  // per behaviour
  std::string link_rule_;
  observer::Snapshot snapshot_;
  bool has_state_ = false;
  std::uint64_t step_ = 0;
  std::vector<Trail> trails_;
  std::deque<Flash> flashes_;
  observer::DrawingSet drawings_;
  std::vector<std::string> drawing_layers_;
  std::optional<Extent> seen_;
};

}  // namespace ascari::viewer
