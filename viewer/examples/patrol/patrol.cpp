// patrol: drives a unicycle (x, y, theta; v, w) round a closed route of waypoints, and
// publishes the route and its current target as drawings for the viewers: the example of
// ascari/drawing.hpp. The route is drawn once, in init(); the target layer is redrawn only
// when the target changes, so that viewers are sent drawings only then.
//
// Parameters:
//   route      (required)   the waypoints [[x, y], ...], at least two, in metres
//   v          1.0          speed (m/s)
//   k_w        2.0          turn gain (1/s): w = k_w * heading error
//   tolerance  0.5          distance (m) at which a waypoint counts as reached
//   colour     [90, 90, 90] the route's colour, [red, green, blue] from 0 to 255
//
// Example:
//   - agent: guard
//     BEHAVIOR: unicycle
//     CONTROLLER: patrol
//     INITIAL: {x: 0, y: 0, theta: 0}
//     route: [[0, 0], [20, 0], [20, 10]]
#include <ascari/control_law.hpp>

#include <array>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace {

class Patrol : public ascari::ControlLaw {
public:
  static ascari::PluginDescription describe() {
    return {"patrol",
            "1.0",
            "Drives a unicycle round the closed `route` and draws the route and its current target for the viewers.",
            {{"route", "", "waypoints [[x, y], ...] in metres, at least two"},
             {"v", "1.0", "speed (m/s)"},
             {"k_w", "2.0", "turn gain (1/s): w = k_w * heading error"},
             {"tolerance", "0.5", "distance (m) at which a waypoint counts as reached"},
             {"colour", "[90, 90, 90]", "the route's colour [red, green, blue], 0-255"}}};
  }

  void init(ascari::AgentSetup& agent) override {
    const ascari::Parameters& p = agent.parameters();
    for (const auto& w : p.get<std::vector<std::array<double, 2>>>("route")) route_.push_back({w[0], w[1]});
    if (route_.size() < 2) throw std::invalid_argument("route: expected at least two waypoints");
    v_ = p.get("v", 1.0);
    k_w_ = p.get("k_w", 2.0);
    tolerance_ = p.get("tolerance", 0.5);
    const auto rgb = p.get<std::array<int, 3>>("colour", {90, 90, 90});
    colour_ = {static_cast<std::uint8_t>(rgb[0]), static_cast<std::uint8_t>(rgb[1]), static_cast<std::uint8_t>(rgb[2]), 255};
    x_ = agent.state("x");
    y_ = agent.state("y");
    theta_ = agent.state("theta");
    v_id_ = agent.command("v");
    w_id_ = agent.command("w");
    name_ = agent.name();

    std::vector<ascari::Point> loop = route_;
    loop.push_back(route_.front());
    agent.drawings().layer("route").polyline(loop, {colour_.r, colour_.g, colour_.b, 140}, 2).points(route_, colour_, 7);
    target_ = &agent.drawings().layer("target");
    show_target();
  }

  void control(ascari::ControlStep& step) override {
    const ascari::Point goal = route_[next_];
    double dx = goal.x - step.state(x_), dy = goal.y - step.state(y_);
    if (std::hypot(dx, dy) < tolerance_) {
      next_ = (next_ + 1) % route_.size();
      show_target();
      dx = route_[next_].x - step.state(x_);
      dy = route_[next_].y - step.state(y_);
    }
    const double raw = std::atan2(dy, dx) - step.state(theta_);
    const double error = std::remainder(raw, 2 * M_PI);
    step.command(v_id_, v_ * std::max(0.0, std::cos(error)));
    step.command(w_id_, k_w_ * error);
  }

private:
  void show_target() {
    target_->clear();
    target_->circle(route_[next_], 1.5, colour_, false, 2).text({route_[next_].x + 1.8, route_[next_].y + 1.8}, name_ + "'s next", colour_, 11);
  }

  std::vector<ascari::Point> route_;
  std::size_t next_ = 0;
  double v_ = 1, k_w_ = 2, tolerance_ = 0.5;
  ascari::Color colour_;
  ascari::StateId x_{}, y_{}, theta_{};
  ascari::CommandId v_id_{}, w_id_{};
  std::string name_;
  ascari::Drawing* target_ = nullptr;
};

}  // namespace

ASCARI_PLUGIN(Patrol)
