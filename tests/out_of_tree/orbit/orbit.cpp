// Keeps a unicycle on a circle around `center`: steer toward the tangent of the circle, with a
// correction proportional to the radial error.
#include <ascari/control_law.hpp>

#include <array>
#include <cmath>

class Orbit : public ascari::ControlLaw {
public:
  static ascari::PluginDescription describe() {
    return {"orbit",
            "1.0",
            "Circles around a point at a given radius and speed.",
            {{"center", "[0, 0]", "centre of the orbit [x, y] (m)"},
             {"radius", "5", "orbit radius (m)"},
             {"speed", "1", "forward speed (m/s)"},
             {"gain", "1", "radial correction gain (rad/m)"}}};
  }

  void init(ascari::AgentSetup& agent) override {
    center_ = agent.parameters().get("center", std::array<double, 2>{0, 0});
    radius_ = agent.parameters().get("radius", 5.0);
    speed_ = agent.parameters().get("speed", 1.0);
    gain_ = agent.parameters().get("gain", 1.0);
    x_ = agent.state("x");
    y_ = agent.state("y");
    theta_ = agent.state("theta");
    v_ = agent.command("v");
    w_ = agent.command("w");
  }

  void control(ascari::ControlStep& step) override {
    const double dx = step.state(x_) - center_[0], dy = step.state(y_) - center_[1];
    const double r = std::hypot(dx, dy);
    // Counter-clockwise tangent, turned inward or outward by the radial error.
    const double heading = std::atan2(dy, dx) + M_PI / 2 + std::atan(gain_ * (r - radius_));
    const double error = std::remainder(heading - step.state(theta_), 2 * M_PI);
    step.command(v_, speed_);
    step.command(w_, speed_ / radius_ + 4.0 * error);
  }

private:
  std::array<double, 2> center_{};
  double radius_ = 0, speed_ = 0, gain_ = 0;
  ascari::StateId x_{}, y_{}, theta_{};
  ascari::CommandId v_{}, w_{};
};

ASCARI_PLUGIN(Orbit)
