// The bundled consensus and rendezvous control laws in whole runs: what the algorithms
// promise, checked on the true states with ideal, range-limited and lossy communication.
#include "engine.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

using namespace ascari;

namespace {

std::string world_text(const std::string& agents, const std::string& communication = "") {
  return R"(
WORLD:
  TIME_STEP: 0.01
  CONTROL_PERIOD: 0.1
  SEED: 5
  BEHAVIORS:
  - name: bot
    states: [x, y, theta]
    control_commands: [v, w, consensus_value]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  AGENTS:
)" + agents + (communication.empty() ? "" : "  COMMUNICATION:\n" + communication);
}

struct World {
  explicit World(const std::string& yaml) : config(parse_world(yaml, "apps.yaml", {})), plugins({ASCARI_PLUGIN_DIR}), engine(config, plugins, 1) {}
  void until(double t) {
    while (engine.database().time() < t - 1e-9) engine.step();
  }
  std::vector<double> values() const {
    std::vector<double> v;
    for (std::size_t i = 0; i < engine.database().size(); ++i) v.push_back(engine.database().command(i)[2]);
    return v;
  }
  double diameter() const {
    const StateDatabase& db = engine.database();
    double d = 0;
    for (std::size_t a = 0; a < db.size(); ++a)
      for (std::size_t b = a + 1; b < db.size(); ++b) d = std::max(d, std::hypot(db.state(a)[0] - db.state(b)[0], db.state(a)[1] - db.state(b)[1]));
    return d;
  }
  WorldConfig config;
  PluginLoader plugins;
  Engine engine;
};

double spread(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()) - *std::min_element(v.begin(), v.end()); }
double mean(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size()); }

const std::string ten_on_a_line =
    "  - {agent: c, COUNT: 10, BEHAVIOR: bot, CONTROLLER: consensus, COMMUNICATION_AREA: circle(1.5), INITIAL: {x: 'i', y: 0, theta: 0},"
    " value: 'i', epsilon: ";

}  // namespace

TEST(Consensus, EveryoneReachesTheAverageWithIdealCommunication) {
  World run(world_text(ten_on_a_line + "0.05}\n"));
  run.until(0.05);
  EXPECT_DOUBLE_EQ(mean(run.values()), 4.5);
  run.until(3);
  for (double x : run.values()) EXPECT_NEAR(x, 4.5, 1e-6);
  // The metrics say the same: each agent's latest value, and its history from its first update.
  for (std::size_t i = 0; i < 10; ++i) {
    const Metrics& m = *run.engine.metrics(i);
    ASSERT_EQ(m.values().size(), 1u);
    EXPECT_NEAR(m.values()[0].second, 4.5, 1e-6);
    ASSERT_EQ(m.series().size(), 1u);
    EXPECT_GE(m.series()[0].samples.size(), 29u);
    EXPECT_EQ(m.series()[0].samples.back().second, m.values()[0].second);
  }
}

TEST(Consensus, OnALineOfNeighboursTheAverageIsKept) {
  // range with equal radii: each hears the one or two next to it (a path graph, symmetric).
  World run(world_text(ten_on_a_line + "0.3}\n", "  - plugin: range\n"));
  run.until(5);
  EXPECT_GT(spread(run.values()), 0.1) << "a path graph agrees slowly";
  EXPECT_NEAR(mean(run.values()), 4.5, 1e-9) << "symmetric links keep the sum";
  run.until(60);
  for (double x : run.values()) EXPECT_NEAR(x, 4.5, 1e-3);
}

TEST(Consensus, UnderLossesTheyStillAgree) {
  World run(world_text(ten_on_a_line + "0.05}\n", "  - plugin: drop\n    probability: 0.3\n"));
  run.until(30);
  EXPECT_LT(spread(run.values()), 1e-3);
  EXPECT_NEAR(mean(run.values()), 4.5, 1.0) << "near the average, not on it: losses break the symmetry";
}

TEST(Rendezvous, AGroupOnACircleMeetsInTheMiddle) {
  const std::string agents =
      "  - {agent: r, COUNT: 8, BEHAVIOR: bot, CONTROLLER: rendezvous, COMMUNICATION_AREA: circle(8),"
      " INITIAL: {x: '5*cos(2*pi*i/8)', y: '5*sin(2*pi*i/8)', theta: 'i'}}\n";
  for (const std::string& communication : {std::string(), std::string("  - plugin: range\n")}) {
    World run(world_text(agents, communication));
    const double start = run.diameter();
    EXPECT_NEAR(start, 10, 1e-9);
    run.until(5);
    const double middle = run.diameter();
    EXPECT_LT(middle, start);
    run.until(30);
    EXPECT_LT(run.diameter(), 0.5) << (communication.empty() ? "ideal" : "range");
    EXPECT_LT(run.diameter(), middle);
  }
}

TEST(Rendezvous, AnAgentThatHearsNobodyStaysPut) {
  World run(world_text("  - {agent: alone, BEHAVIOR: bot, CONTROLLER: rendezvous, INITIAL: {x: 3, y: 4, theta: 1}}\n"));
  run.until(2);
  EXPECT_DOUBLE_EQ(run.engine.database().state(0)[0], 3);
  EXPECT_DOUBLE_EQ(run.engine.database().state(0)[1], 4);
}
