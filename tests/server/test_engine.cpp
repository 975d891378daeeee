#include "engine.hpp"
#include "simulation_run.hpp"

#include "process.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <sstream>

using namespace ascari;

namespace {

PluginLoader plugins() { return PluginLoader({ASCARI_TEST_PLUGIN_DIR, ASCARI_PLUGIN_DIR}); }

WorldConfig demo_world() { return load_world_file(std::string(ASCARI_TEST_DATA_DIR) + "/../configs/demo.yaml"); }

std::string world_with(const std::string& agents, const std::string& settings = "") {
  return R"(
WORLD:
  TIME_STEP: 0.01
)" + settings + R"(
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  - name: counter
    states: [x, y, theta]
    control_commands: [v, w, calls]
    DYNAMIC_MAP: {x: 'v', y: '1', theta: '0'}
  - name: drifter
    states: [p, q]
    DYNAMIC_MAP: {p: '1', q: '-2'}
  AGENTS:
)" + agents;
}

std::vector<double> all_states(const StateDatabase& db) {
  std::vector<double> out;
  for (std::size_t i = 0; i < db.size(); ++i) out.insert(out.end(), db.state(i).begin(), db.state(i).end());
  return out;
}

std::vector<double> run_demo(unsigned threads, int steps) {
  const WorldConfig world = demo_world();
  PluginLoader p = plugins();
  Engine engine(world, p, threads);
  EXPECT_EQ(engine.threads(), threads);
  for (int k = 0; k < steps; ++k) engine.step();
  return all_states(engine.database());
}

}  // namespace

TEST(Engine, SameResultBitForBitWithAnyThreadCount) {
  const std::vector<double> one = run_demo(1, 3000);
  const std::vector<double> two = run_demo(2, 3000);
  const std::vector<double> three = run_demo(3, 3000);
  ASSERT_EQ(one.size(), 90u);
  EXPECT_EQ(0, std::memcmp(one.data(), two.data(), one.size() * sizeof(double)));
  EXPECT_EQ(0, std::memcmp(one.data(), three.data(), one.size() * sizeof(double)));
}

TEST(Engine, GoToGoalReachesTheGoal) {
  const WorldConfig world = parse_world(world_with(R"(
  - agent: r
    BEHAVIOR: unicycle
    CONTROLLER: go_to_goal
    INITIAL: {x: 0, y: 0, theta: 2}
    goal: [3, -4]
)"),
                                        "g.yaml", {});
  PluginLoader p = plugins();
  Engine engine(world, p, 1);
  for (int k = 0; k < 3000; ++k) engine.step();
  const auto x = engine.database().state(0);
  EXPECT_LT(std::hypot(x[0] - 3, x[1] + 4), 0.06);
}

TEST(Engine, AnAgentWithoutControllerGetsZeroCommandsAndIsIntegrated) {
  const WorldConfig world = parse_world(world_with(R"(
  - agent: d
    BEHAVIOR: drifter
    INITIAL: {p: 1, q: 0}
  - agent: paper
    BEHAVIOR: unicycle
    INITIAL: {x: 3, y: 3, theta: 0}
)"),
                                        "d.yaml", {});
  PluginLoader p = plugins();
  Engine engine(world, p, 1);
  for (int k = 0; k < 100; ++k) engine.step();
  const StateDatabase& db = engine.database();
  EXPECT_EQ(db.step(), 100u);
  EXPECT_NEAR(db.time(), 1.0, 1e-12);
  EXPECT_NEAR(db.state(0)[0], 2.0, 1e-9);
  EXPECT_NEAR(db.state(0)[1], -2.0, 1e-9);
  EXPECT_EQ(db.state(1)[0], 3.0);
  EXPECT_EQ(db.command(1)[0], 0.0);
}

TEST(Engine, ControlLawRunsEveryControlPeriodAndCommandsHold) {
  const WorldConfig world = parse_world(world_with(R"(
  - agent: c
    BEHAVIOR: counter
    CONTROLLER: counting_law
    INITIAL: {x: 0, y: 0, theta: 0}
    v: 2
)",
                                                   "  CONTROL_PERIOD: 0.05\n"),
                                        "c.yaml", {});
  ASSERT_EQ(world.control_every, 5u);
  PluginLoader p = plugins();
  Engine engine(world, p, 1);
  for (int k = 0; k < 12; ++k) engine.step();  // control at steps 0, 5, 10
  EXPECT_EQ(engine.database().command(0)[2], 3.0);
  EXPECT_NEAR(engine.database().state(0)[0], 12 * 0.01 * 2.0, 1e-12);  // v held between calls
  engine.reset();
  EXPECT_EQ(engine.database().step(), 0u);
  EXPECT_EQ(engine.database().state(0)[0], 0.0);
  engine.step();
  EXPECT_EQ(engine.database().command(0)[2], 1.0);  // the law was reset too
}

TEST(Engine, AThrowingControlLawNamesAgentAndStep) {
  const WorldConfig world = parse_world(world_with(R"(
  - agent: good
    BEHAVIOR: unicycle
    CONTROLLER: counting_law
    INITIAL: {x: 0, y: 0, theta: 0}
  - agent: bad
    BEHAVIOR: unicycle
    CONTROLLER: throwing_law
    INITIAL: {x: 0, y: 0, theta: 0}
    fail_at_step: 7
)"),
                                        "t.yaml", {});
  for (unsigned threads : {1u, 2u}) {
    PluginLoader p = plugins();
    Engine engine(world, p, threads);
    for (int k = 0; k < 7; ++k) engine.step();
    try {
      engine.step();
      FAIL();
    } catch (const ControlLawError& e) {
      EXPECT_EQ(e.agent(), "bad");
      EXPECT_EQ(e.step(), 7u);
      EXPECT_STREQ(e.what(), "agent 'bad', step 7: control law failed in control: sensor exploded");
    }
    EXPECT_EQ(engine.database().step(), 7u);
  }
}

TEST(Engine, AFailingInitIsReported) {
  const WorldConfig world = parse_world(world_with(R"(
  - agent: bad
    BEHAVIOR: unicycle
    CONTROLLER: throwing_law
    INITIAL: {x: 0, y: 0, theta: 0}
    fail_in_init: true
)"),
                                        "t.yaml", {});
  PluginLoader p = plugins();
  try {
    Engine engine(world, p, 1);
    FAIL();
  } catch (const ControlLawError& e) {
    EXPECT_STREQ(e.what(), "agent 'bad', step 0: control law failed in init: refusing to start");
  }
}

TEST(Engine, ANonFiniteCommandIsAnError) {
  const WorldConfig world = parse_world(world_with(R"(
  - agent: n
    BEHAVIOR: unicycle
    CONTROLLER: nan_law
    INITIAL: {x: 0, y: 0, theta: 0}
    nan_at_step: 3
)"),
                                        "n.yaml", {});
  PluginLoader p = plugins();
  Engine engine(world, p, 1);
  for (int k = 0; k < 3; ++k) engine.step();
  try {
    engine.step();
    FAIL();
  } catch (const ControlLawError& e) {
    EXPECT_NE(std::string(e.what()).find("agent 'n', step 3: control law set command 'w' to a non-finite value"), std::string::npos)
        << e.what();
  }
}

TEST(Engine, AMissingControllerIsAConfigErrorAtItsPlace) {
  const WorldConfig world = parse_world(world_with(R"(
  - agent: r
    BEHAVIOR: unicycle
    CONTROLLER: no_such_law
    INITIAL: {x: 0, y: 0, theta: 0}
)"),
                                        "m.yaml", {});
  PluginLoader p = plugins();
  try {
    Engine engine(world, p, 1);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("m.yaml:21:17: CONTROLLER of agent 'r': no control law plugin 'no_such_law'", 0), 0u)
        << e.what();
  }
}

TEST(SimulationRun, RecordsEveryRecordPeriodWithTheUnionOfStates) {
  const WorldConfig world = parse_world(world_with(R"(
  - agent: u
    BEHAVIOR: unicycle
    INITIAL: {x: 0.5, y: 0, theta: 0}
  - agent: d
    BEHAVIOR: drifter
    INITIAL: {p: 0, q: 0}
)",
                                                   "  RECORD_PERIOD: 0.02\n"),
                                        "r.yaml", {});
  PluginLoader p = plugins();
  Engine engine(world, p, 1);
  RunOptions options;
  options.duration = 0.05;
  options.record = test::temp_path("union.csv");
  std::atomic<bool> stop{false};
  std::ostringstream progress;
  const RunSummary summary = run_simulation(engine, options, stop, progress);
  EXPECT_EQ(summary.steps, 5u);
  EXPECT_TRUE(summary.failure.empty());
  EXPECT_EQ(test::read_file(options.record),
            "t,agent,x,y,theta,p,q\n"
            "0,u,0.5,0,0,,\n0,d,,,,0,0\n"
            "0.02,u,0.5,0,0,,\n0.02,d,,,,0.02,-0.04\n"
            "0.04,u,0.5,0,0,,\n0.04,d,,,,0.04,-0.08\n");
}

TEST(SimulationRun, AFailureKeepsTheRecordCompleteUpToTheLastStep) {
  const WorldConfig world = parse_world(world_with(R"(
  - agent: bad
    BEHAVIOR: unicycle
    CONTROLLER: throwing_law
    INITIAL: {x: 0, y: 0, theta: 0}
    fail_at_step: 3
)"),
                                        "f.yaml", {});
  PluginLoader p = plugins();
  Engine engine(world, p, 1);
  RunOptions options;
  options.duration = 1.0;
  options.record = test::temp_path("failure.csv");
  std::atomic<bool> stop{false};
  std::ostringstream progress;
  const RunSummary summary = run_simulation(engine, options, stop, progress);
  EXPECT_EQ(summary.steps, 3u);
  EXPECT_EQ(summary.failure, "agent 'bad', step 3: control law failed in control: sensor exploded");
  EXPECT_EQ(test::read_file(options.record), "t,agent,x,y,theta\n0,bad,0,0,0\n0.01,bad,0.01,0,0\n0.02,bad,0.02,0,0\n0.03,bad,0.03,0,0\n");
}

TEST(SimulationRun, PacesToTheRequestedRealTimeFactor) {
  const WorldConfig world = parse_world(world_with(R"(
  - agent: d
    BEHAVIOR: drifter
    INITIAL: {p: 0, q: 0}
)"),
                                        "p.yaml", {});
  PluginLoader p = plugins();
  Engine engine(world, p, 1);
  RunOptions options;
  options.duration = 0.5;
  options.real_time_factor = 5;  // 0.5 s simulated must take at least 0.1 s
  std::atomic<bool> stop{false};
  std::ostringstream progress;
  const RunSummary summary = run_simulation(engine, options, stop, progress);
  EXPECT_GE(summary.wall_time, 0.1);
  EXPECT_LE(summary.rtf, 5.0 + 1e-9);
}
