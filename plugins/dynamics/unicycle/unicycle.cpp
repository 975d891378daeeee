// The unicycle as code: x' = v cos(theta), y' = v sin(theta), theta' = w. Same model as the
// paper's DYNAMIC_MAP, for behaviours that name `dynamics: unicycle`.
#include <ascari/dynamics.hpp>

#include <cmath>

namespace {

class Unicycle : public ascari::Dynamics {
public:
  static ascari::PluginDescription describe() {
    return {"unicycle", "1.0", "Unicycle kinematics: states x, y, theta; control commands v (m/s), w (rad/s).", {}};
  }

  void init(const ascari::DynamicsSetup& setup) override {
    x_ = setup.state("x");
    y_ = setup.state("y");
    theta_ = setup.state("theta");
    v_ = setup.command("v");
    w_ = setup.command("w");
    if (setup.states.size() != 3) throw std::invalid_argument("unicycle dynamics needs exactly the states x, y, theta");
  }

  void derivative(double, std::span<const double> x, std::span<const double> u, std::span<double> xdot) const override {
    xdot[x_] = u[v_] * std::cos(x[theta_]);
    xdot[y_] = u[v_] * std::sin(x[theta_]);
    xdot[theta_] = u[w_];
  }

private:
  std::size_t x_ = 0, y_ = 0, theta_ = 0, v_ = 0, w_ = 0;
};

}  // namespace

ASCARI_PLUGIN(Unicycle)
