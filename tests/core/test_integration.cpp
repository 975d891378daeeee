// Integrators against closed forms (hand-derived vectors, explicit tolerances) and their
// convergence orders, for the expression map and the native plugin alike.
#include "integration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

using namespace ascari;

namespace {

const char* unicycle_world = R"(
WORLD:
  BEHAVIORS:
  - name: map
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP:
      x: 'v*cos(theta)'
      y: 'v*sin(theta)'
      theta: 'w'
  - name: native
    states: [x, y, theta]
    control_commands: [v, w]
    dynamics: unicycle
  AGENTS:
  - agent: a
    BEHAVIOR: map
    INITIAL: {x: 0, y: 0, theta: 0}
)";

struct Arc {
  double x, y, theta;
};
// Constant v, w from the origin heading along x: a circle arc of radius v/w.
Arc closed_form(double v, double w, double t) {
  return {v / w * std::sin(w * t), v / w * (1 - std::cos(w * t)), w * t};
}

class Integration : public ::testing::TestWithParam<const char*> {
protected:
  Integration()
      : world(parse_world(unicycle_world, "unicycle.yaml", {})), plugins({ASCARI_PLUGIN_DIR}),
        model(std::make_shared<BehaviorModel>(world.behaviors[std::string(GetParam()) == "map" ? 0 : 1], world, plugins)),
        workspace({model}) {}

  double error_after(Integrator method, double dt, double duration) {
    double x[3] = {0, 0, 0};
    const double u[2] = {1.5, 0.8};
    const auto steps = static_cast<int>(std::llround(duration / dt));
    for (int k = 0; k < steps; ++k) integrate_step(method, workspace.evaluator(0), k * dt, dt, x, u, workspace);
    const Arc exact = closed_form(u[0], u[1], duration);
    return std::hypot(std::hypot(x[0] - exact.x, x[1] - exact.y), x[2] - exact.theta);
  }

  WorldConfig world;
  PluginLoader plugins;
  std::shared_ptr<BehaviorModel> model;
  Workspace workspace;
};

}  // namespace

TEST_P(Integration, EulerFollowsTheArc) { EXPECT_LT(error_after(Integrator::euler, 1e-4, 2.0), 1e-3); }

TEST_P(Integration, Rk4FollowsTheArcClosely) { EXPECT_LT(error_after(Integrator::rk4, 1e-2, 2.0), 1e-8); }

TEST_P(Integration, EulerErrorShrinksLinearly) {
  const double coarse = error_after(Integrator::euler, 0.02, 2.0), fine = error_after(Integrator::euler, 0.01, 2.0);
  EXPECT_NEAR(coarse / fine, 2.0, 0.15);
}

TEST_P(Integration, Rk4ErrorShrinksWithTheFourthPower) {
  const double coarse = error_after(Integrator::rk4, 0.2, 2.0), fine = error_after(Integrator::rk4, 0.1, 2.0);
  EXPECT_NEAR(coarse / fine, 16.0, 1.6);
}

TEST_P(Integration, HeadingIsExactForConstantTurnRate) {
  double x[3] = {0, 0, 0.25};
  const double u[2] = {0.0, -0.5};
  for (int k = 0; k < 1000; ++k) integrate_step(Integrator::euler, workspace.evaluator(0), k * 1e-3, 1e-3, x, u, workspace);
  EXPECT_NEAR(x[2], 0.25 - 0.5, 1e-12);
  EXPECT_EQ(x[0], 0.0);
}

INSTANTIATE_TEST_SUITE_P(MapAndPlugin, Integration, ::testing::Values("map", "native"));

TEST(BehaviorModel, MapAndPluginAgreeToRounding) {
  const WorldConfig world = parse_world(unicycle_world, "unicycle.yaml", {});
  PluginLoader plugins({ASCARI_PLUGIN_DIR});
  auto map = std::make_shared<BehaviorModel>(world.behaviors[0], world, plugins);
  auto native = std::make_shared<BehaviorModel>(world.behaviors[1], world, plugins);
  auto f = map->make_evaluator(), g = native->make_evaluator();
  const double x[3] = {1, 2, 0.7}, u[2] = {0.3, -2};
  double a[3], b[3];
  f->evaluate(0, x, u, a);
  g->evaluate(0, x, u, b);
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(a[j], b[j], 1e-15);
}

TEST(BehaviorModel, ExpressionsSeeTimeAndWorldVariables) {
  const WorldConfig world = parse_world(R"(
WORLD:
  gain: 3
  BEHAVIORS:
  - name: clock
    states: [s]
    DYNAMIC_MAP: {s: 'gain*t'}
  AGENTS:
  - {agent: c, BEHAVIOR: clock, INITIAL: {s: 0}}
)",
                                        "clock.yaml", {});
  PluginLoader plugins({});
  auto model = std::make_shared<BehaviorModel>(world.behaviors[0], world, plugins);
  Workspace w({model});
  double s[1] = {0};
  for (int k = 0; k < 10; ++k) integrate_step(Integrator::rk4, w.evaluator(0), k * 0.1, 0.1, s, {}, w);
  EXPECT_NEAR(s[0], 1.5, 1e-12);  // integral of 3t over [0, 1]
}

// The engine integrates the agents of a behaviour together, in batches: each agent must end
// where it would alone, bit for bit, for both integrators, the map and the plugin.
TEST_P(Integration, AgentsTogetherEndAsEachAlone) {
  const std::size_t agents = 2 * Workspace::batch + 7;
  std::vector<double> together(3 * agents), commands(2 * agents);
  for (std::size_t a = 0; a < agents; ++a) {
    together[3 * a] = 0.1 * static_cast<double>(a);
    together[3 * a + 1] = -0.3 * static_cast<double>(a);
    together[3 * a + 2] = 0.05 * static_cast<double>(a) - 2;
    commands[2 * a] = 1.0 + 0.01 * static_cast<double>(a);
    commands[2 * a + 1] = 0.2 - 0.003 * static_cast<double>(a);
  }
  for (Integrator method : {Integrator::euler, Integrator::rk4}) {
    std::vector<double> alone = together, both = together;
    for (int k = 0; k < 5; ++k) {
      integrate_agents(method, workspace.evaluator(0), k * 0.01, 0.01, agents, both, commands, workspace);
      for (std::size_t a = 0; a < agents; ++a)
        integrate_step(method, workspace.evaluator(0), k * 0.01, 0.01, {alone.data() + 3 * a, 3}, {commands.data() + 2 * a, 2}, workspace);
    }
    EXPECT_EQ(std::memcmp(alone.data(), both.data(), alone.size() * sizeof(double)), 0);
  }
}
