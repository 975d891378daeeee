// traffic_control: unicycles travel the nodes and arcs of a topological map (the world
// variable MAP, see traffic_map.hpp) from goal to goal, and a resource-locking protocol over
// broadcast claims (resource_locks.hpp) keeps any two of them off the same node or arc at the
// same time, for any communication range and any loss: without news a robot waits.
//
// A robot holds the node it stands on from the start. To go on it plans the shortest way to
// its current goal and requests the next hop, the arc and the node at its end together; it
// drives only once they are granted, and may request the hop after while it drives, so that
// it passes nodes without stopping when the way is free. It releases a node once farther
// than MAP radius + `clearance` from it, and an arc on reaching the node at its end.
//
// Holding a node while waiting for the next can deadlock (two robots face to face on a lane,
// a ring of them round a block). A waiting robot plans again around what the others hold and
// request at once when the claims it knows show it in a cycle of waits with the youngest
// request of the cycle, and after `replan_after` seconds (randomised up to twice that, to
// break ties) in any case; when that gives the same hop, it steps aside to a free
// neighbouring node, if there is one, to let the others pass. A wait longer than
// `deadlock_after` is counted as a deadlock: what is not avoided is measured.
//
// Every `period` seconds a robot broadcasts its claims (held, requested, request stamp,
// Lamport clock) and, with `relay`, the newest claims it heard of every other robot.
// Every agent of the world must run traffic_control: a robot waits for news of all of them.
//
// Parameters:
//   start           (required)  the node the robot starts on: a name of MAP, or its index in it
//   goals           (required)  nodes to visit in turn (a first goal equal to start is skipped)
//   loop            false  after the last goal, start again from the first
//   protocol        locks  `none` ignores the locks: a baseline that collides, for comparison
//   period          0.1    seconds between broadcasts
//   relay           true   pass on the others' newest claims
//   clearance       0.5    m beyond the MAP radius at which a node left is released
//   arrival         0.3 * radius   m from a node at which it is reached (below the MAP radius)
//   replan_after    3      seconds of waiting before planning around the others
//   deadlock_after  20     seconds of waiting counted as a deadlock
//   detour          20     m: the planning cost of a node or arc another robot claims
//   k_v, k_w, v_max, w_max, tolerance   the steering (as go_to_goal)
// States x, y, theta and commands v, w are required.
//
// Metrics: goals_reached, wait_time (s waiting at a node for a grant), deadlocks, replans,
// and completion_time (when the last goal is reached; never with loop).
#include "resource_locks.hpp"
#include "traffic/palette.hpp"
#include "traffic/traffic_map.hpp"

#include <ascari/periodic.hpp>
#include <ascari/steering.hpp>
#include <ascari/transceiver.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <numbers>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace {

using ascari::traffic::Claims;
using ascari::traffic::MapNode;
using ascari::traffic::Resource;
using ascari::traffic::ResourceLocks;
using ascari::traffic::TrafficMap;

// Beyond this heading error (rad) a robot turns on the spot instead of driving, so that it
// stays on the lane of the arc it holds.
constexpr double max_heading_error = 0.25;


double wrap(double angle) { return angle - 2.0 * std::numbers::pi * std::nearbyint(angle / (2.0 * std::numbers::pi)); }

const ascari::Value& required(const ascari::Parameters& p, const std::string& key) {
  if (const ascari::Value* v = p.find(key)) return *v;
  const std::string& where = p.value().where();
  throw ascari::ParameterError((where.empty() ? "" : where + ": ") + p.owner() + ": missing parameter '" + key + "'");
}

class TrafficControl : public ascari::ControlLaw {
public:
  static ascari::PluginDescription describe() {
    return {"traffic_control",
            "1.0",
            "Travel the nodes and arcs of the world's MAP from goal to goal; a resource-locking protocol over broadcast "
            "claims keeps any two robots off one node or arc at a time, under any range and loss (robots wait instead).",
            ascari::Steering::parameters(
                {{"start", "", "node the robot starts on (a name of MAP, or its index)"},
                 {"goals", "", "nodes to visit in turn"},
                 {"loop", "false", "after the last goal, start again from the first"},
                 {"protocol", "locks", "locks, or none: ignore the locks (a baseline that collides)"},
                 {"period", "0.1", "seconds between broadcasts of the claims (> 0)"},
                 {"relay", "true", "pass on the newest claims heard of the others"},
                 {"clearance", "0.5", "m beyond the MAP radius at which a node left is released"},
                 {"arrival", "0.3*radius", "m from a node at which it is reached (below the MAP radius)"},
                 {"replan_after", "3", "seconds of waiting before planning around the others (randomised up to twice)"},
                 {"deadlock_after", "20", "seconds of waiting counted as a deadlock"},
                 {"detour", "20", "m: planning cost of a node or arc another robot claims"}},
                "steering's stop distance (m); nodes are reached at `arrival`")};
  }

  void init(ascari::AgentSetup& agent) override {
    const ascari::Parameters& p = agent.parameters();
    const ascari::Value* map = agent.world().find("MAP");
    if (!map)
      throw ascari::ParameterError("traffic_control needs the world variable MAP: {radius: R, nodes: {NAME: [x, y], ...}, "
                                   "arcs: [[NAME, NAME], ...]} (docs/examples/traffic-control.md)");
    map_ = TrafficMap::from(*map);

    start_param_ = required(p, "start");
    start_ = map_.node(start_param_, "start");
    const ascari::Value& goals = required(p, "goals");
    if (goals.as_list().empty()) goals.fail("goals: expected at least one node");
    loop_ = p.get("loop", false);
    for (const ascari::Value& g : goals.as_list()) {
      const std::size_t goal = map_.node(g, "goals");
      if (!map_.connected(start_, goal))
        g.fail("goals: node '" + map_.nodes()[goal].name + "' cannot be reached from start '" + map_.nodes()[start_].name +
               "': no MAP arcs join them");
      if (!goals_.empty() && goals_.back() == goal) g.fail("goals: '" + map_.nodes()[goal].name + "' follows itself");
      goals_.push_back(goal);
    }
    if (loop_ && goals_.size() > 1 && goals_.front() == goals_.back())
      goals.fail("goals: with loop, the last goal '" + map_.nodes()[goals_.back()].name + "' is followed by itself, the first");
    if (loop_ && goals_.size() == 1) goals.fail("goals: with loop, give at least two goals");

    const std::string protocol = p.get<std::string>("protocol", "locks");
    if (protocol != "locks" && protocol != "none") p.find("protocol")->fail("protocol: expected locks or none, got '" + protocol + "'");
    ignore_locks_ = protocol == "none";
    period_ = p.number_in("period", 0.1, 1e-9, 1e12);
    broadcast_ = ascari::Periodic(period_);
    relay_ = p.get("relay", true);
    clearance_ = p.number_in("clearance", 0.5, 0, 1e6);
    arrival_ = p.number_in("arrival", 0.3 * map_.radius(), 1e-9, 1e6);
    if (arrival_ >= map_.radius())
      p.find("arrival")->fail("arrival must be below the MAP radius (" + ascari::Value::format_number(map_.radius()) + " m)");
    replan_after_ = p.number_in("replan_after", 3, 1e-9, 1e12);
    deadlock_after_ = p.number_in("deadlock_after", 20, 0, 1e12);
    detour_ = p.number_in("detour", 20, 0, 1e12);
    steering_ = ascari::Steering::from(p);
    x_ = agent.state("x");
    y_ = agent.state("y");
    theta_ = agent.state("theta");
    v_ = agent.command("v");
    w_ = agent.command("w");

    agents_ = &agent.agents();
    self_ = static_cast<std::uint32_t>(std::find(agents_->begin(), agents_->end(), agent.name()) - agents_->begin());
    colour_ = ascari::traffic::robot_colour(self_);
    seed_ = agent.seed();
    control_period_ = agent.control_period();
    channel_ = std::make_unique<ascari::Transceiver<std::vector<Claims>>>(agent, "traffic");
    metrics_ = &agent.metrics();
    claims_layer_ = &agent.drawings().layer("traffic claims");
    if (self_ == 0) draw_map(agent.drawings().layer("traffic map"));
    penalty_.resize(map_.resource_count());
    reset();
  }

  void control(ascari::ControlStep& step) override {
    const double t = step.time();
    const ascari::Point here{step.state(x_), step.state(y_)};
    if (!started_) begin(here);
    if (!ignore_locks_) hear();
    move_along(here, t);
    request_next_hop();
    if (granted()) path_.push_back(requested_node_);
    account_wait(t);
    steer(step, here);
    if (!ignore_locks_ && broadcast_.due(t)) broadcast();
    draw_claims();
  }

  void reset() override {
    locks_ = ResourceLocks(self_, agents_->size(), {map_.node_resource(start_)});
    path_ = {start_};
    goal_ = 0;
    finished_ = started_ = false;
    waiting_since_.reset();
    broadcast_.reset();
    random_.seed(seed_);
    metrics_->clear();
    for (const char* name : {"goals_reached", "wait_time", "deadlocks", "replans"}) metrics_->add(name, 0);
    claims_drawn_ = false;
  }

private:
  // At the first step, where the robot is must be the start node it holds.
  void begin(ascari::Point here) {
    started_ = true;
    const MapNode& s = map_.nodes()[start_];
    const double off = std::hypot(here.x - s.x, here.y - s.y);
    if (off > map_.radius())
      start_param_.fail("start: the robot is at (" + ascari::Value::format_number(here.x) + ", " + ascari::Value::format_number(here.y) +
                        "), " + ascari::Value::format_number(off) + " m from its start node '" + s.name + "' at (" +
                        ascari::Value::format_number(s.x) + ", " + ascari::Value::format_number(s.y) + "), farther than the MAP radius (" +
                        ascari::Value::format_number(map_.radius()) + " m): put its INITIAL x, y on the node");
    if (goals_[goal_] == start_) next_goal(0);
  }

  void hear() {
    const auto on_this_map = [&](const std::vector<Resource>& rs) {
      return std::all_of(rs.begin(), rs.end(), [&](Resource r) { return r < map_.resource_count(); });
    };
    for (const ascari::Message<std::vector<Claims>>& m : channel_->receive())
      for (const Claims& c : m.data) {
        // Claims naming no resource of this map come from no robot on it: they are no news.
        if (!on_this_map(c.held) || !on_this_map(c.requested) || !locks_.hear(c)) continue;
        if (ascari::traffic::overlap(c.held, locks_.held())) {
          // The protocol never grants a held resource, and a robot cannot move before it has
          // heard every other: two robots holding one resource must both have started there.
          const auto shared = std::find_if(c.held.begin(), c.held.end(), [&](Resource r) { return locks_.holds(r); });
          start_param_.fail("start: agents '" + (*agents_)[self_] + "' and '" + (*agents_)[c.origin] + "' both hold " +
                            map_.describe(*shared) + ": two robots cannot start on the same node");
        }
      }
  }

  // Releases what the robot has left behind, and notes its arrival at the next node.
  void move_along(ascari::Point here, double t) {
    if (path_.size() < 2) return;
    const std::size_t from = path_[0], to = path_[1];
    const MapNode &a = map_.nodes()[from], &b = map_.nodes()[to];
    if (std::hypot(here.x - a.x, here.y - a.y) > map_.radius() + clearance_) locks_.release(map_.node_resource(from));
    const double to_b = std::hypot(here.x - b.x, here.y - b.y);
    const double dx = b.x - a.x, dy = b.y - a.y;
    const bool past_b = (here.x - a.x) * dx + (here.y - a.y) * dy >= dx * dx + dy * dy;
    if (to_b < arrival_ || (past_b && to_b < map_.radius())) {
      locks_.release(map_.arc_resource(*map_.arc_between(from, to)));
      locks_.release(map_.node_resource(from));
      path_.erase(path_.begin());
      if (!finished_ && to == goals_[goal_]) {
        metrics_->add("goals_reached");
        next_goal(t);
      }
    }
  }

  void next_goal(double t) {
    if (++goal_ < goals_.size()) return;
    if (loop_) {
      goal_ = 0;
    } else {
      finished_ = true;
      metrics_->set("completion_time", t);
    }
  }

  // The next hop of the shortest way to the goal, from the last node on the robot's way; a
  // goal is a stop, the way on from it is planned there.
  void request_next_hop() {
    if (finished_ || locks_.pending() || path_.size() > 2 || path_.back() == goals_[goal_]) return;
    const std::vector<std::size_t> way = map_.shortest_path(path_.back(), goals_[goal_], {});
    request_hop(path_.back(), way[1]);
  }

  // A hop over a resource the robot still holds (back along the arc it is on) waits for the
  // arrival that releases it.
  bool request_hop(std::size_t from, std::size_t to) {
    const std::vector<Resource> hop = {map_.arc_resource(*map_.arc_between(from, to)), map_.node_resource(to)};
    if (std::any_of(hop.begin(), hop.end(), [&](Resource r) { return locks_.holds(r); })) return false;
    locks_.request(hop);
    requested_node_ = to;
    return true;
  }

  // The baseline takes what it asks for; the protocol, what every other robot lets it take.
  bool granted() {
    if (!locks_.pending()) return false;
    if (!ignore_locks_) return locks_.try_acquire();
    locks_.acquire_unchecked();
    return true;
  }

  void account_wait(double t) {
    if (finished_ || path_.size() > 1) {
      waiting_since_.reset();
      return;
    }
    if (!waiting_since_) {
      waiting_since_ = last_change_ = t;
      next_replan_ = t + replan_delay();
      deadlock_counted_ = false;
    }
    metrics_->add("wait_time", control_period_);
    if (!deadlock_counted_ && t - *waiting_since_ > deadlock_after_) {
      metrics_->add("deadlocks");
      deadlock_counted_ = true;
    }
    // A cycle of waits is broken by its youngest request at once, once the claims of the last
    // change have had time to go round; any other long wait is planned around in time.
    const bool give_way = t >= last_change_ + 4 * period_ && locks_.should_give_way();
    if (give_way || t >= next_replan_) {
      replan();
      last_change_ = t;
      next_replan_ = t + replan_delay();
    }
  }

  double replan_delay() { return replan_after_ * (1.0 + static_cast<double>(random_() >> 11) * 0x1.0p-53); }

  // Plans around what the others claim; when the way is still the hop that waits, steps aside
  // to a free neighbour so that whoever blocks it can pass.
  void replan() {
    std::fill(penalty_.begin(), penalty_.end(), 0.0);
    for (const std::optional<Claims>& c : locks_.known())
      if (c) {
        for (Resource r : c->held) penalty_[r] = detour_;
        for (Resource r : c->requested) penalty_[r] = detour_;
      }
    const std::size_t at = path_[0];
    const std::size_t next = map_.shortest_path(at, goals_[goal_], penalty_)[1];
    if (next != requested_node_) {
      if (request_hop(at, next)) metrics_->add("replans");
      return;
    }
    std::vector<std::size_t> free;
    for (const TrafficMap::Link& l : map_.links(at))
      if (l.node != requested_node_ && penalty_[map_.node_resource(l.node)] == 0 && penalty_[map_.arc_resource(l.arc)] == 0)
        free.push_back(l.node);
    if (free.empty()) return;
    if (request_hop(at, free[random_() % free.size()])) metrics_->add("replans");
  }

  void steer(ascari::ControlStep& step, ascari::Point here) {
    const double theta = step.state(theta_);
    const MapNode* target = &map_.nodes()[path_[0]];
    if (path_.size() >= 2) {
      target = &map_.nodes()[path_[1]];
      // Straight on through the next node: aim at the one after, so as not to slow down.
      if (path_.size() >= 3) {
        const MapNode &a = map_.nodes()[path_[0]], &c = map_.nodes()[path_[2]];
        if (std::abs(wrap(std::atan2(c.y - target->y, c.x - target->x) - std::atan2(target->y - a.y, target->x - a.x))) < max_heading_error)
          target = &c;
      }
    } else if (std::hypot(here.x - target->x, here.y - target->y) < arrival_) {
      target = nullptr;
    }
    ascari::UnicycleCommand command;
    if (target) {
      command = steering_.toward(here.x, here.y, theta, target->x, target->y);
      if (std::abs(wrap(std::atan2(target->y - here.y, target->x - here.x) - theta)) > max_heading_error) command.v = 0;
    }
    step.command(v_, command.v);
    step.command(w_, command.w);
  }

  void broadcast() {
    std::size_t n = 0;
    const auto put = [&](const Claims& c) {
      if (n == outgoing_.size()) outgoing_.push_back(c);
      else outgoing_[n] = c;  // reuses the buffers of the last broadcast
      ++n;
    };
    put(locks_.issue());
    if (relay_)
      for (const std::optional<Claims>& c : locks_.known())
        if (c) put(*c);
    outgoing_.resize(n);
    channel_->send(outgoing_);
  }

  void draw_map(ascari::Drawing& layer) const {
    const ascari::Color grey{150, 150, 150, 255};
    for (const ascari::traffic::MapArc& arc : map_.arcs())
      layer.line({map_.nodes()[arc.a].x, map_.nodes()[arc.a].y}, {map_.nodes()[arc.b].x, map_.nodes()[arc.b].y}, grey, 2);
    for (const MapNode& n : map_.nodes()) {
      layer.circle({n.x, n.y}, map_.radius(), grey, false, 1);
      layer.text({n.x + map_.radius(), n.y + map_.radius()}, n.name, grey, 11);
    }
  }

  // What the robot holds, filled in its colour, and what it requests, outlined; redrawn only
  // when that changes.
  void draw_claims() {
    if (claims_drawn_ && locks_.held() == drawn_held_ && locks_.requested() == drawn_requested_) return;
    claims_drawn_ = true;
    drawn_held_ = locks_.held();
    drawn_requested_ = locks_.requested();
    claims_layer_->clear();
    const ascari::Color faint{colour_.r, colour_.g, colour_.b, 110};
    const auto draw = [&](Resource r, bool held) {
      if (r < map_.nodes().size()) {
        const MapNode& n = map_.nodes()[r];
        claims_layer_->circle({n.x, n.y}, map_.radius(), held ? faint : colour_, held, 2);
      } else {
        const ascari::traffic::MapArc& arc = map_.arcs()[r - map_.nodes().size()];
        const MapNode &a = map_.nodes()[arc.a], &b = map_.nodes()[arc.b];
        claims_layer_->line({a.x, a.y}, {b.x, b.y}, held ? faint : colour_, held ? 8 : 2);
      }
    };
    for (Resource r : drawn_held_) draw(r, true);
    for (Resource r : drawn_requested_) draw(r, false);
  }

  // Configuration.
  TrafficMap map_;
  ascari::Value start_param_;
  std::size_t start_ = 0;
  std::vector<std::size_t> goals_;
  bool loop_ = false, ignore_locks_ = false, relay_ = true;
  double period_ = 0.1, clearance_ = 0.5, arrival_ = 0.15, replan_after_ = 3, deadlock_after_ = 20, detour_ = 20, control_period_ = 0.1;
  ascari::Steering steering_;
  ascari::StateId x_{}, y_{}, theta_{};
  ascari::CommandId v_{}, w_{};
  const std::vector<std::string>* agents_ = nullptr;
  std::uint32_t self_ = 0;
  std::uint64_t seed_ = 0;
  ascari::Color colour_;
  std::unique_ptr<ascari::Transceiver<std::vector<Claims>>> channel_;
  ascari::Metrics* metrics_ = nullptr;
  ascari::Drawing* claims_layer_ = nullptr;

  // Where the robot is in its journey.
  ResourceLocks locks_{0, 0, {}};
  std::vector<std::size_t> path_;  // the node it was last on, then the nodes it holds ahead, in order
  std::size_t requested_node_ = 0;
  std::size_t goal_ = 0;
  bool started_ = false, finished_ = false;
  std::optional<double> waiting_since_;
  double next_replan_ = 0, last_change_ = 0;
  bool deadlock_counted_ = false;
  ascari::Periodic broadcast_;
  std::mt19937_64 random_;

  // Buffers kept from step to step.
  std::vector<double> penalty_;
  std::vector<Claims> outgoing_;
  std::vector<Resource> drawn_held_, drawn_requested_;
  bool claims_drawn_ = false;
};

}  // namespace

ASCARI_PLUGIN(TrafficControl)
