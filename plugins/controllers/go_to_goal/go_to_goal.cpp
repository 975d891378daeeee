// Drives a unicycle (states x, y, theta; commands v, w) to a goal point: speed proportional
// to the distance, turn rate proportional to the heading error, both saturated.
#include <ascari/control_law.hpp>
#include <ascari/steering.hpp>

#include <array>

namespace {

class GoToGoal : public ascari::ControlLaw {
public:
  static ascari::PluginDescription describe() {
    return {"go_to_goal",
            "1.0",
            "Drives a unicycle (x, y, theta; v, w) to the point `goal`, slowing down as it arrives.",
            ascari::Steering::parameters({{"goal", "", "goal point [x, y] in metres"}}, "distance (m) at which the agent stops")};
  }

  void init(ascari::AgentSetup& agent) override {
    const ascari::Parameters& p = agent.parameters();
    goal_ = p.get<std::array<double, 2>>("goal");
    steering_ = ascari::Steering::from(p);
    x_ = agent.state("x");
    y_ = agent.state("y");
    theta_ = agent.state("theta");
    v_ = agent.command("v");
    w_ = agent.command("w");
  }

  void control(ascari::ControlStep& step) override {
    const ascari::UnicycleCommand c = steering_.toward(step.state(x_), step.state(y_), step.state(theta_), goal_[0], goal_[1]);
    step.command(v_, c.v);
    step.command(w_, c.w);
  }

private:
  std::array<double, 2> goal_{};
  ascari::Steering steering_;
  ascari::StateId x_{}, y_{}, theta_{};
  ascari::CommandId v_{}, w_{};
};

}  // namespace

ASCARI_PLUGIN(GoToGoal)
