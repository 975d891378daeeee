// rendezvous: unicycles meet without a leader. Every `period` seconds each agent broadcasts
// its position on `topic`; at every control step it steers toward the centroid of its own
// position and the latest positions of the neighbours it heard in the last `memory` seconds.
// With a connected communication graph the group contracts to a point; an agent that hears
// nobody stops where it is.
//
// Parameters:
//   period      0.1           seconds between broadcasts, > 0
//   memory      0.5           seconds a neighbour's position is used after it was sent, > 0
//   topic       "rendezvous"  topic of the broadcasts
//   k_v, k_w, v_max, w_max, tolerance   the steering (as go_to_goal: 0.5, 2, 1, 2, 0.05)
//
// States x, y, theta and commands v, w are required.
#include <ascari/neighbours.hpp>
#include <ascari/periodic.hpp>
#include <ascari/steering.hpp>
#include <ascari/transceiver.hpp>

#include <memory>
#include <string>

namespace {

struct Position {
  double x = 0, y = 0;
  template <class Archive>
  void serialize(Archive& a) {
    a(x, y);
  }
};

class Rendezvous : public ascari::ControlLaw {
public:
  static ascari::PluginDescription describe() {
    return {"rendezvous",
            "1.0",
            "Leaderless rendezvous of unicycles: broadcast the position, steer toward the centroid of the positions "
            "heard from neighbours (and one's own).",
            ascari::Steering::parameters({{"period", "0.1", "seconds between broadcasts (> 0)"},
                                          {"memory", "0.5", "seconds a neighbour's position counts after it was sent (> 0)"},
                                          {"topic", "rendezvous", "topic of the broadcasts"}},
                                         "distance (m) to the centroid at which to stop")};
  }

  void init(ascari::AgentSetup& agent) override {
    const ascari::Parameters& p = agent.parameters();
    broadcast_ = ascari::Periodic(p.number_in("period", 0.1, 1e-9, 1e12));
    memory_ = p.number_in("memory", 0.5, 1e-9, 1e12);
    steering_ = ascari::Steering::from(p);
    x_ = agent.state("x");
    y_ = agent.state("y");
    theta_ = agent.state("theta");
    v_ = agent.command("v");
    w_ = agent.command("w");
    channel_ = std::make_unique<ascari::Transceiver<Position>>(agent, p.get<std::string>("topic", "rendezvous"));
    neighbours_.reserve(8);
  }

  void control(ascari::ControlStep& step) override {
    const double t = step.time(), x = step.state(x_), y = step.state(y_);
    neighbours_.receive_from(*channel_);
    neighbours_.forget_older_than(t, memory_);
    double cx = x, cy = y;
    for (const auto& n : neighbours_) {
      cx += n.data.x;
      cy += n.data.y;
    }
    const double count = 1.0 + static_cast<double>(neighbours_.size());
    const ascari::UnicycleCommand c = steering_.toward(x, y, step.state(theta_), cx / count, cy / count);
    step.command(v_, c.v);
    step.command(w_, c.w);
    if (broadcast_.due(t)) channel_->send(Position{x, y});
  }

  void reset() override {
    neighbours_.clear();
    broadcast_.reset();
  }
  void destroy() override {}

private:
  ascari::Periodic broadcast_;
  double memory_ = 0.5;
  ascari::Steering steering_;
  ascari::StateId x_{}, y_{}, theta_{};
  ascari::CommandId v_{}, w_{};
  std::unique_ptr<ascari::Transceiver<Position>> channel_;
  ascari::Neighbours<Position> neighbours_;
};

}  // namespace

ASCARI_PLUGIN(Rendezvous)
