// traffic_map: the traffic graph of the world variable MAP (plugins/shared/traffic), owned by the
// server. It draws the graph for the viewers, and from the TRUE states of the robots at every
// control step, not from what they claim, it finds the node or arc each one occupies (see
// occupancy.hpp) and reports the ground truth of traffic control:
//
//   conflicts      two robots on one node or arc, counted once per contact: a pair that stays
//                  on the same resource is one conflict
//   conflict_time  s in conflict, summed over pairs
//   off_map        s off every node and lane, summed over robots
//   nodes_visited  arrivals at a node other than the last one the robot was on (throughput)
//
// Each sample stands for one control period. It publishes nothing to the agents: the
// traffic_control law needs nothing from the infrastructure (its safety rests on its own
// claims alone), and it hears nothing.
//
//   WORLD_PLUGINS:
//   - plugin: traffic_map
//     lane: 0.3          # m, at most the MAP radius; default 0.6 * MAP radius
//     agents: [r0, r1]   # default: every agent with states x and y
//
// Layers: "traffic map" (arcs, node discs and names, drawn once) and "occupancy" (each occupied
// node or arc in the colour of the robot on it, as traffic_control colours its claims;
// conflicts in red, with the robots' names).
#include "occupancy.hpp"
#include "traffic/palette.hpp"

#include <ascari/world_plugin.hpp>

#include <algorithm>
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace {

using ascari::traffic::Resource;
using ascari::traffic::TrafficMap;

constexpr ascari::Color conflict_red{255, 0, 0, 255};
constexpr ascari::Color map_grey{150, 150, 150, 255};

class TrafficMapWorld : public ascari::WorldPlugin {
public:
  static ascari::PluginDescription describe() {
    return {"traffic_map",
            "1.0",
            "The traffic graph of the world's MAP, drawn for viewers; from the robots' true states at every control step, the "
            "node and arc each occupies and the ground truth: conflicts, conflict_time, off_map, nodes_visited. Publishes nothing.",
            {{"lane", "0.6*radius", "m from an arc within which a robot off every node is on it, else off the map (<= MAP radius)"},
             {"agents", "all", "the agents that drive on the map (all: every agent with states x and y)"}}};
  }

  void init(ascari::WorldSetup& world) override {
    world_ = &world;
    const ascari::Parameters& p = world.parameters();
    for (const std::string& key : p.keys())
      if (key != "lane" && key != "agents") p.find(key)->fail("traffic_map: unknown parameter '" + key + "' (expected lane and agents)");
    const ascari::Value* map = world.world().find("MAP");
    if (!map)
      throw ascari::ParameterError("traffic_map needs the world variable MAP: {radius: R, nodes: {NAME: [x, y], ...}, "
                                   "arcs: [[NAME, NAME], ...]} (docs/examples/traffic-control.md)");
    map_ = std::make_unique<TrafficMap>(TrafficMap::from(*map));
    lane_ = p.number_in("lane", 0.6 * map_->radius(), 1e-9, 1e6);
    // Wider than a node disc, the lanes of two arcs from one node would overlap beyond the disc
    // by whole areas, each point there as near one arc as the other.
    if (lane_ > map_->radius())
      p.find("lane")->fail("lane must be at most the MAP radius (" + ascari::Value::format_number(map_->radius()) + " m), got " +
                           ascari::Value::format_number(lane_) + ": wider lanes would overlap beyond the node discs");
    if (const ascari::Value* agents = p.find("agents")) {
      for (const ascari::Value& name : agents->as_list()) {
        const std::vector<std::string>& names = world.agents();
        const auto at = std::find(names.begin(), names.end(), name.as_string());
        if (at == names.end()) name.fail("agents: no agent '" + name.as_string() + "' in the world");
        const auto i = static_cast<std::size_t>(at - names.begin());
        if (std::find(robots_.begin(), robots_.end(), i) != robots_.end()) name.fail("agents: '" + name.as_string() + "' is listed twice");
        robots_.push_back(i);
        named_.push_back(&name);
      }
    }
    period_ = world.control_period();
    draw_map(world.drawings().layer("traffic map"));
    occupancy_layer_ = &world.drawings().layer("occupancy");
    reset();
  }

  void update(const ascari::AgentStates& states) override {
    if (!occupancy_) begin(states);
    for (std::size_t k = 0; k < robots_.size(); ++k) {
      const ascari::AgentView& a = states.agents[robots_[k]];
      positions_[k] = {a.x, a.y};
    }
    occupancy_->update(positions_);
    report();
    if (occupancy_->occupied() != drawn_) draw_occupancy();
  }

  void reset() override {
    if (occupancy_) occupancy_->reset();
    report();
    drawn_.assign(robots_.size(), std::nullopt);
    occupancy_layer_->clear();
  }

private:
  // At the first update, when the agents' state names are known: the robots named in `agents`
  // must have states x and y; without `agents`, the robots are every agent that has them.
  void begin(const ascari::AgentStates& states) {
    const auto has_xy = [&](std::size_t i) {
      const std::vector<std::string>* s = states.agents[i].state_names;
      return s && std::find(s->begin(), s->end(), "x") != s->end() && std::find(s->begin(), s->end(), "y") != s->end();
    };
    for (std::size_t k = 0; k < named_.size(); ++k)
      if (!has_xy(robots_[k])) named_[k]->fail("agents: agent '" + named_[k]->as_string() + "' has no states x and y");
    if (named_.empty())
      for (std::size_t i = 0; i < states.agents.size(); ++i)
        if (has_xy(i)) robots_.push_back(i);
    occupancy_ = std::make_unique<ascari::traffic::Occupancy>(*map_, lane_, robots_.size(), period_);
    positions_.resize(robots_.size());
    drawn_.assign(robots_.size(), std::nullopt);
  }

  void report() {
    const ascari::traffic::OccupancyTotals t = occupancy_ ? occupancy_->totals() : ascari::traffic::OccupancyTotals{};
    ascari::Metrics& m = world_->metrics();
    m.set("conflicts", static_cast<double>(t.conflicts));
    m.set("conflict_time", t.conflict_time);
    m.set("off_map", t.off_map);
    m.set("nodes_visited", static_cast<double>(t.nodes_visited));
  }

  ascari::Point at(std::size_t node) const { return {map_->nodes()[node].x, map_->nodes()[node].y}; }

  void draw_map(ascari::Drawing& layer) const {
    for (const ascari::traffic::MapArc& arc : map_->arcs()) layer.line(at(arc.a), at(arc.b), map_grey, 2);
    for (std::size_t k = 0; k < map_->nodes().size(); ++k) {
      layer.circle(at(k), map_->radius(), map_grey, false, 1);
      layer.text({at(k).x + map_->radius(), at(k).y + map_->radius()}, map_->nodes()[k].name, map_grey, 11);
    }
  }

  // Each occupied resource in its robot's colour, or red with the names of the robots on it.
  void draw_occupancy() {
    drawn_ = occupancy_->occupied();
    occupancy_layer_->clear();
    std::vector<std::pair<Resource, std::size_t>> on;  // (resource, robot), sorted
    for (std::size_t k = 0; k < drawn_.size(); ++k)
      if (drawn_[k]) on.emplace_back(*drawn_[k], k);
    std::sort(on.begin(), on.end());
    for (std::size_t begin = 0, end = 0; begin < on.size(); begin = end) {
      while (end < on.size() && on[end].first == on[begin].first) ++end;
      const Resource r = on[begin].first;
      const bool conflict = end - begin > 1;
      const ascari::Color c = conflict ? conflict_red : ascari::traffic::robot_colour(robots_[on[begin].second]);
      ascari::Point label;
      if (r < map_->nodes().size()) {
        occupancy_layer_->circle(at(r), map_->radius(), {c.r, c.g, c.b, 110}, true, 2);
        if (conflict) occupancy_layer_->circle(at(r), map_->radius(), c, false, 3);
        label = {at(r).x + map_->radius(), at(r).y - map_->radius()};
      } else {
        const ascari::traffic::MapArc& arc = map_->arcs()[r - map_->nodes().size()];
        occupancy_layer_->line(at(arc.a), at(arc.b), {c.r, c.g, c.b, 160}, conflict ? 10 : 6);
        label = {(at(arc.a).x + at(arc.b).x) / 2, (at(arc.a).y + at(arc.b).y) / 2};
      }
      if (!conflict) continue;
      std::string names;
      for (std::size_t k = begin; k < end; ++k) names += (k > begin ? ", " : "") + world_->agents()[robots_[on[k].second]];
      occupancy_layer_->text(label, names, conflict_red, 12);
    }
  }

  ascari::WorldSetup* world_ = nullptr;
  std::unique_ptr<TrafficMap> map_;
  std::unique_ptr<ascari::traffic::Occupancy> occupancy_;
  double lane_ = 0.3;
  std::vector<std::size_t> robots_;          // agent indices of the robots watched
  std::vector<const ascari::Value*> named_;  // their names in `agents`, if given
  double period_ = 0.1;
  std::vector<ascari::Point> positions_;
  std::vector<std::optional<Resource>> drawn_;
  ascari::Drawing* occupancy_layer_ = nullptr;
};

}  // namespace

ASCARI_PLUGIN(TrafficMapWorld)
