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
            {{"goal", "", "goal point [x, y] in metres"},
             {"k_v", "0.5", "speed gain (1/s): v = k_v * distance"},
             {"k_w", "2.0", "turn gain (1/s): w = k_w * heading error"},
             {"v_max", "1.0", "speed limit (m/s)"},
             {"w_max", "2.0", "turn-rate limit (rad/s)"},
             {"tolerance", "0.05", "distance (m) at which the agent stops"}}};
  }

  void init(ascari::AgentSetup& agent) override {
    const ascari::Parameters& p = agent.parameters();
    goal_ = p.get<std::array<double, 2>>("goal");
    steering_.k_v = p.get("k_v", steering_.k_v);
    steering_.k_w = p.get("k_w", steering_.k_w);
    steering_.v_max = p.get("v_max", steering_.v_max);
    steering_.w_max = p.get("w_max", steering_.w_max);
    steering_.tolerance = p.get("tolerance", steering_.tolerance);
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
