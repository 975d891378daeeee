// The paper's mixed world (section 5) on this machine: one real agent whose robot is the
// firmware in simavr, driven by ascari-agent over a pty, and two simulated agents in
// ascari-server, all running the same collision_avoidance law. The real agent's odometry
// closes the loop into the server as state reports; the agents hear each other through the
// server. One simulated agent meets the robot head-on and must steer around it; the other,
// alone in a lane of its own, goes straight: the difference is the robot.
#include "process.hpp"
#include "record.hpp"
#include "robot_bench.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <set>
#include <tuple>

using namespace ascari::test;


TEST(MixedWorld, SimulatedAgentsAvoidARealRobotOnTheFirmware) {
  RobotBench robot("mixed_world");
  const std::string config = temp_path("mixed_world.yaml");
  std::ofstream(config) << R"(
WORLD:
  TIME_STEP: 0.01
  CONTROL_PERIOD: 0.05
  DURATION: 5
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  AGENTS:
  - agent: r1
    SIMULATED: 0
    ADDRESS: 127.0.0.1:)" << free_udp_port() << R"(
    BEHAVIOR: unicycle
    CONTROLLER: collision_avoidance
    INITIAL: {x: 0, y: 0, theta: 0}
    ROBOT: {serial: )" << robot.port() << R"(, max_linear_speed: 0.3, frame_timeout: 2}
    goal: [3, 0]
    v_max: 0.3
  - agent: s
    COUNT: 2
    BEHAVIOR: unicycle
    CONTROLLER: collision_avoidance
    INITIAL: {x: 2.5, y: '5*i', theta: 3.141592653589793}
    goal: [-0.5, '5*i']
    v_max: 0.3
)";
  const std::string port_file = temp_path("mixed_world.port"), record = temp_path("mixed_world.csv"),
                    stats_file = temp_path("mixed_world.json"), agent_record = temp_path("mixed_world_r1.csv");
  Process server({ASCARI_BIN_DIR "/ascari-server", config, "--port", "0", "--port-file", port_file, "--record", record, "--stats",
                  stats_file, "--quiet"});
  const std::string port = wait_for_port_file(port_file);
  ASSERT_FALSE(port.empty());
  const ProcessResult agent = run({ASCARI_BIN_DIR "/ascari-agent", config, "--agent", "r1", "--server", "127.0.0.1:" + port,
                                   "--duration", "4.8", "--record", agent_record},
                                  std::chrono::seconds(20));
  ASSERT_EQ(agent.exit_code, 0) << agent.err;
  const ProcessResult r = server.wait(std::chrono::seconds(20));
  ASSERT_EQ(r.exit_code, 0) << r.err;

  // The robot's trajectory in the server is its odometry, report after report: every state
  // the server recorded for r1 is one the agent read from its robot.
  std::set<std::tuple<double, double, double>> odometry = {{0, 0, 0}};  // and INITIAL, before the first report
  for (const CsvRow& row : read_csv(agent_record)) odometry.insert({row.at("x"), row.at("y"), row.at("theta")});
  const auto rows = read_record(record);
  const std::vector<CsvRow>& r1 = rows.at("r1");
  const std::vector<CsvRow>& s0 = rows.at("s_0");
  const std::vector<CsvRow>& s1 = rows.at("s_1");
  ASSERT_EQ(r1.size(), 101u);  // every control period, 5 s
  for (const CsvRow& row : r1)
    EXPECT_TRUE(odometry.contains({row.at("x"), row.at("y"), row.at("theta")})) << "t = " << row.at("t") << ": x = " << row.at("x");
  EXPECT_GT(r1.back().at("x"), 0.5) << "the robot drove toward its goal";

  // The simulated agent in the robot's way steers around it and keeps its distance; the one in
  // the empty lane goes straight.
  double closest = 1e9, s0_aside = 0, r1_aside = 0;
  for (std::size_t k = 0; k < r1.size(); ++k) {
    closest = std::min(closest, std::hypot(r1[k].at("x") - s0[k].at("x"), r1[k].at("y") - s0[k].at("y")));
    s0_aside = std::max(s0_aside, std::abs(s0[k].at("y")));
    r1_aside = std::max(r1_aside, std::abs(r1[k].at("y")));
    EXPECT_EQ(s1[k].at("y"), 5.0);
  }
  EXPECT_GE(closest, 0.5) << "collision_avoidance's safety distance";
  EXPECT_GT(s0_aside, 0.2) << "the simulated agent turned away from the robot";
  EXPECT_GT(r1_aside, 0.1) << "the robot, hearing the simulated agent through the server, turned away too";

  const nlohmann::json stats = nlohmann::json::parse(read_file(stats_file));
  const nlohmann::json& real = stats.at("real_agents");
  EXPECT_EQ(real.at("datagrams_refused"), 0);
  EXPECT_GT(real.at("agents").at(0).at("messages_in"), 0);
  EXPECT_GT(real.at("agents").at(0).at("messages_out"), 0);
}
