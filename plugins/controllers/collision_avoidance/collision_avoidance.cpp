// collision_avoidance: unicycles go to their goals without running into each other, using
// only the states their neighbours broadcast. Each agent broadcasts its pose and speed every
// `period` seconds; at every control step it predicts where each neighbour heard in the last
// `memory` seconds is now (straight on at its speed) and steers along
//
//   u = attraction to the goal + sum over neighbours closer than `influence` of a repulsion
//       growing as 1/d - 1/influence, turned by `bias` radians (to the right by default, so
//       that agents meeting head-on pass each other instead of stopping face to face),
//
// and it does not move forward while a neighbour is ahead (within 90 degrees of its heading)
// closer than `safety` + `margin`: it turns on the spot instead. Agents then wait rather than
// collide when messages are lost, and go on once they hear each other again.
//
// Parameters:
//   goal        (required)  [x, y] in metres
//   safety      0.5   m: the distance never to go below
//   margin      0.3   m: braking starts this much farther
//   influence   2.5   m: neighbours farther than this are ignored
//   repulsion   1.5   gain of the repulsion
//   bias        -0.5  radians the repulsion is turned by (negative: to the right)
//   period      0.1   seconds between broadcasts
//   memory      0.5   seconds a neighbour's state counts after it was sent
//   k_v, k_w, v_max, w_max, tolerance   the steering (as go_to_goal)
// States x, y, theta and commands v, w are required.
#include <ascari/neighbours.hpp>
#include <ascari/periodic.hpp>
#include <ascari/steering.hpp>
#include <ascari/transceiver.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <string>

namespace {

struct Pose {
  double x = 0, y = 0, theta = 0, v = 0;
  template <class Archive>
  void serialize(Archive& a) {
    a(x, y, theta, v);
  }
};

class CollisionAvoidance : public ascari::ControlLaw {
public:
  static ascari::PluginDescription describe() {
    return {"collision_avoidance",
            "1.0",
            "Go to `goal` avoiding neighbours known from their broadcast states: attraction plus biased repulsion, "
            "and no forward motion while a neighbour is ahead closer than safety + margin.",
            ascari::Steering::parameters({{"goal", "", "goal point [x, y] in metres"},
                                          {"safety", "0.5", "distance (m) never to go below"},
                                          {"margin", "0.3", "braking starts this much (m) farther"},
                                          {"influence", "2.5", "neighbours farther (m) are ignored"},
                                          {"repulsion", "1.5", "gain of the repulsion"},
                                          {"bias", "-0.5", "angle (rad) the repulsion is turned by; negative: to the right"},
                                          {"period", "0.1", "seconds between broadcasts (> 0)"},
                                          {"memory", "0.5", "seconds a neighbour's state counts after it was sent (> 0)"}},
                                         "distance (m) to the goal at which to stop")};
  }

  void init(ascari::AgentSetup& agent) override {
    const ascari::Parameters& p = agent.parameters();
    goal_ = p.get<std::array<double, 2>>("goal");
    safety_ = p.number_in("safety", 0.5, 0, 1e6);
    margin_ = p.number_in("margin", 0.3, 0, 1e6);
    influence_ = p.number_in("influence", 2.5, 1e-9, 1e6);
    repulsion_ = p.number_in("repulsion", 1.5, 0, 1e6);
    bias_ = p.number_in("bias", -0.5, -3.2, 3.2);
    broadcast_ = ascari::Periodic(p.number_in("period", 0.1, 1e-9, 1e12));
    memory_ = p.number_in("memory", 0.5, 1e-9, 1e12);
    steering_ = ascari::Steering::from(p);
    x_ = agent.state("x");
    y_ = agent.state("y");
    theta_ = agent.state("theta");
    v_ = agent.command("v");
    w_ = agent.command("w");
    channel_ = std::make_unique<ascari::Transceiver<Pose>>(agent, "pose");
    neighbours_.reserve(8);
  }

  void control(ascari::ControlStep& step) override {
    const double t = step.time(), x = step.state(x_), y = step.state(y_), theta = step.state(theta_);
    neighbours_.receive_from(*channel_);
    neighbours_.forget_older_than(t, memory_);

    // Where to head: the goal, pushed away from the neighbours near enough.
    const ascari::UnicycleCommand to_goal = steering_.toward(x, y, theta, goal_[0], goal_[1]);
    double ux = goal_[0] - x, uy = goal_[1] - y;
    const double to_goal_distance = std::hypot(ux, uy);
    if (to_goal_distance > 1.0) {
      ux /= to_goal_distance;
      uy /= to_goal_distance;
    }
    bool blocked = false;
    const double c = std::cos(bias_), s = std::sin(bias_);
    for (const auto& n : neighbours_) {
      const Pose& pose = n.data;
      const double age = t - n.sent_at;
      const double nx = pose.x + pose.v * std::cos(pose.theta) * age, ny = pose.y + pose.v * std::sin(pose.theta) * age;
      const double rx = x - nx, ry = y - ny, d = std::hypot(rx, ry);
      if (d >= influence_ || d <= 0) continue;
      const double push = repulsion_ * (1.0 / d - 1.0 / influence_) / d;
      ux += push * (c * rx - s * ry);
      uy += push * (s * rx + c * ry);
      const bool ahead = -(rx * std::cos(theta) + ry * std::sin(theta)) > 0;
      blocked = blocked || (ahead && d < safety_ + margin_);
    }
    ascari::UnicycleCommand command = to_goal;
    if (!neighbours_.empty() && to_goal.v != 0) {
      // Steer along u, as fast as the goal allows.
      const ascari::UnicycleCommand along = steering_.toward(x, y, theta, x + ux, y + uy);
      command.w = along.w;
      command.v = std::min(to_goal.v, steering_.v_max * std::max(0.0, std::cos(std::atan2(uy, ux) - theta)));
    }
    if (blocked) command.v = 0;
    step.command(v_, command.v);
    step.command(w_, command.w);

    if (broadcast_.due(t)) channel_->send(Pose{x, y, theta, command.v});
  }

  void reset() override {
    neighbours_.clear();
    broadcast_.reset();
  }
  void destroy() override {}

private:
  std::array<double, 2> goal_{};
  double safety_ = 0.5, margin_ = 0.3, influence_ = 2.5, repulsion_ = 1.5, bias_ = -0.5, memory_ = 0.5;
  ascari::Periodic broadcast_;
  ascari::Steering steering_;
  ascari::StateId x_{}, y_{}, theta_{};
  ascari::CommandId v_{}, w_{};
  std::unique_ptr<ascari::Transceiver<Pose>> channel_;
  ascari::Neighbours<Pose> neighbours_;
};

}  // namespace

ASCARI_PLUGIN(CollisionAvoidance)
