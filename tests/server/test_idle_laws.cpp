// Control laws that idle between events (ControlStep::idle_until): when they run, what wakes
// them, the mail they leave untaken meanwhile, and the same runs in threads and processes.
#include "engine.hpp"
#include "process.hpp"
#include "record.hpp"

#include <ascari/periodic.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

using namespace ascari;

namespace {

enum Command { calls, last_call, heard, got };

// Times in quarters of a second: sums of them are exact. The states integrate the commands,
// so that a record shows when each law ran and what it heard. `range` with circle(1): agents
// at x 100 and beyond do not hear those at 0.
std::string idle_world(const std::string& agents, const std::string& settings = "") {
  return "WORLD:\n  TIME_STEP: 0.25\n" + settings + R"(
  COMMUNICATION:
  - plugin: range
  BEHAVIORS:
  - name: idler
    states: [x, y, n, h, g]
    control_commands: [calls, last_call, heard, got]
    DYNAMIC_MAP: {x: '0', y: '0', n: 'calls', h: 'heard', g: 'got'}
  AGENTS:
)" + agents;
}

// The law by name for an engine given the tests' plugins, by path for a server.
std::string idler(const std::string& name, double x, const std::string& parameters, const std::string& law = "idling_law") {
  return "  - {agent: " + name + ", BEHAVIOR: idler, CONTROLLER: " + law + ", COMMUNICATION_AREA: circle(1), INITIAL: {x: " +
         std::to_string(x) + ", y: 0, n: 0, h: 0, g: 0}" + parameters + "}\n";
}

struct World {
  WorldConfig world;
  PluginLoader plugins{{ASCARI_TEST_PLUGIN_DIR, ASCARI_PLUGIN_DIR}};
  std::unique_ptr<Engine> engine;
  World(const std::string& yaml, unsigned threads) : world(parse_world(yaml, "idle.yaml", {})) {
    engine = std::make_unique<Engine>(world, plugins, threads);
  }
  // Runs the control steps at 0, 0.25, ... up to `time`.
  void run_until(double time) {
    while (engine->database().time() <= time) engine->step();
  }
  double command(std::size_t agent, Command c) const { return engine->database().command(agent)[c]; }
};

}  // namespace

TEST(IdleLaws, AnIdleLawRunsWhenItsTimeComesAndItsCommandsHold) {
  // Many agents, more than the control pass looks ahead, every other one idling.
  std::string agents;
  for (int i = 0; i < 24; ++i) agents += idler("a" + std::to_string(i), 10.0 * i, i % 2 ? "" : ", idle: 1");
  for (unsigned threads : {1u, 2u}) {
    World w(idle_world(agents), threads);
    w.run_until(0.5);
    EXPECT_EQ(w.command(0, calls), 1) << threads;
    EXPECT_EQ(w.command(1, calls), 3) << threads;
    w.run_until(2.0);
    for (std::size_t i = 0; i < 24; i += 2) {
      EXPECT_EQ(w.command(i, calls), 3) << i << ", " << threads;  // at 0, 1 and 2
      EXPECT_EQ(w.command(i, last_call), 2.0) << i << ", " << threads;
      EXPECT_EQ(w.command(i + 1, calls), 9) << i + 1 << ", " << threads;  // at every step
    }
    // Held between the calls: 1 for 4 steps, 2 for 4, then 3 for the last.
    EXPECT_EQ(w.engine->database().state(0)[2], (1 * 4 + 2 * 4 + 3) * 0.25) << threads;
    w.engine->reset();
    w.run_until(0.0);
    EXPECT_EQ(w.command(0, calls), 1) << threads;  // reset: it runs at the first step again
  }
}

TEST(IdleLaws, AMessageWakesAnIdleLaw) {
  World w(idle_world(idler("talker", 0, ", talk_at: 0.5") + idler("listener", 0.5, ", idle: 100")), 1);
  w.run_until(0.5);
  EXPECT_EQ(w.command(1, calls), 1);
  w.run_until(3.0);
  EXPECT_EQ(w.command(1, calls), 2);  // at 0, and at 0.75, when the message sent at 0.5 came
  EXPECT_EQ(w.command(1, last_call), 0.75);
  EXPECT_EQ(w.command(1, heard), 1);
  EXPECT_EQ(w.command(1, got), 0.5);
}

TEST(IdleLaws, MailLeftUntakenByAnIdleLawIsReadIntactWhenItWakes) {
  // The listener is woken by the message at 0.75, leaves it, and idles until 2.75, while a
  // pair far away keeps the router's delivery lists turning over at every step.
  const std::string agents = idler("talker", 0, ", talk_at: 0.5") + idler("listener", 0.5, ", idle: 2, read_from: 2") +
                             idler("noise", 100, ", talk_at: 0, talk_every: 0.25") + idler("ear", 100.5, "");
  for (unsigned threads : {1u, 2u}) {
    World w(idle_world(agents), threads);
    w.run_until(2.5);
    EXPECT_EQ(w.command(1, calls), 2) << threads;
    EXPECT_EQ(w.command(1, heard), 0) << threads;
    w.run_until(2.75);
    EXPECT_EQ(w.command(1, calls), 3) << threads;
    EXPECT_EQ(w.command(1, heard), 1) << threads;
    EXPECT_EQ(w.command(1, got), 0.5) << threads;
    EXPECT_EQ(w.command(3, heard), 11) << threads;  // the noise, sent at 0 ... 2.5
  }
}

TEST(IdleLaws, IdleLawsGiveTheSameRecordInThreadsAndProcesses) {
  std::string agents;
  for (int i = 0; i < 12; ++i) {
    const double x = 0.6 * i;  // each hears its neighbours
    agents += idler("s" + std::to_string(i), x, ", idle: " + std::to_string(0.25 * (i % 5)) + ", talk_at: " + std::to_string(0.25 * i) +
                                                   ", talk_every: " + std::to_string(0.25 * (1 + i % 3)) + ", read_from: " +
                                                   std::to_string(0.25 * (i % 4)),
                    ASCARI_TEST_PLUGIN_DIR "/idling_law.so");
  }
  const std::string config = test::temp_path("idle-laws.yaml");
  std::ofstream(config) << idle_world(agents, "  DURATION: 20\n");
  const std::string server = ASCARI_BIN_DIR "/ascari-server";
  const std::string one = test::temp_path("idle-1.csv"), two = test::temp_path("idle-2.csv"), processes = test::temp_path("idle-p.csv");
  ASSERT_EQ(test::run({server, config, "--quiet", "--record", one}).exit_code, 0);
  ASSERT_EQ(test::run({server, config, "--quiet", "--threads", "2", "--record", two}).exit_code, 0);
  const test::ProcessResult r = test::run_with_agent_processes(config, {"--quiet", "--record", processes}, {"s1", "s2,s7"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string reference = test::read_file(one);
  EXPECT_EQ(std::count(reference.begin(), reference.end(), '\n'), 1 + 81 * 12);
  EXPECT_EQ(test::first_difference(reference, test::read_file(two)), "");
  EXPECT_EQ(test::first_difference(reference, test::read_file(processes)), "");
}

TEST(IdleLaws, PeriodicNextIsNeverAfterTheTimeItIsDueAt) {
  // Periods and offsets that meet the steps exactly and not, with steps of 0.01 s.
  for (const auto& [period, offset] : {std::pair{0.1, 0.0}, {0.1, 0.037}, {0.03, 0.005}, {0.0125, 0.0}, {0.001, 0.0}}) {
    Periodic p(period, offset);
    for (int k = 0; k < 2000; ++k) {
      const double t = k * 0.01;
      const double next = p.next();
      const bool due = p.due(t);
      EXPECT_FALSE(due && t < next) << period << ", " << offset << ", step " << k;
      if (due) {
        EXPECT_GT(p.next(), t) << period << ", " << offset << ", step " << k;  // and idles after
      }
    }
  }
}
