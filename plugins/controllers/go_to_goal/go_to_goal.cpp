// Drives a unicycle (states x, y, theta; commands v, w) to a goal point: speed proportional
// to the distance, turn rate proportional to the heading error, both saturated.
#include <ascari/control_law.hpp>

#include <algorithm>
#include <array>
#include <cmath>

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
    k_v_ = p.get("k_v", 0.5);
    k_w_ = p.get("k_w", 2.0);
    v_max_ = p.get("v_max", 1.0);
    w_max_ = p.get("w_max", 2.0);
    tolerance_ = p.get("tolerance", 0.05);
    x_ = agent.state("x");
    y_ = agent.state("y");
    theta_ = agent.state("theta");
    v_ = agent.command("v");
    w_ = agent.command("w");
  }

  void control(ascari::ControlStep& step) override {
    const double dx = goal_[0] - step.state(x_), dy = goal_[1] - step.state(y_);
    // sqrt rather than hypot, and a rounding wrap rather than remainder: this runs for every
    // agent at every control step, and those two libm calls were a third of its cost.
    const double distance = std::sqrt(dx * dx + dy * dy);
    if (distance < tolerance_) {
      step.command(v_, 0.0);
      step.command(w_, 0.0);
      return;
    }
    const double raw = std::atan2(dy, dx) - step.state(theta_);
    const double error = raw - 2.0 * M_PI * std::nearbyint(raw / (2.0 * M_PI));
    // Turn on the spot first when the goal is behind.
    const double alignment = std::max(0.0, std::cos(error));
    step.command(v_, std::clamp(k_v_ * distance * alignment, -v_max_, v_max_));
    step.command(w_, std::clamp(k_w_ * error, -w_max_, w_max_));
  }

private:
  std::array<double, 2> goal_{};
  double k_v_ = 0, k_w_ = 0, v_max_ = 0, w_max_ = 0, tolerance_ = 0;
  ascari::StateId x_{}, y_{}, theta_{};
  ascari::CommandId v_{}, w_{};
};

}  // namespace

ASCARI_PLUGIN(GoToGoal)
