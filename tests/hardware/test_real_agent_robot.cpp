// A real agent on its robot: ascari-agent runs the unchanged go_to_goal control law on an
// agent marked SIMULATED: 0 whose ROBOT is the firmware in simavr (ascari-robot-sim) behind a
// pty. Its commands go over serial, its states come back from the robot's odometry.
#include "robot_bench.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <fstream>
#include <sstream>
#include <thread>

using namespace ascari;
using namespace ascari::test;

namespace {
// One real agent r1 driving from (1, 2) to (3, 2) with go_to_goal, on the ROBOT given.
std::string real_world(const std::string& robot) {
  return R"(
WORLD:
  TIME_STEP: 0.01
  CONTROL_PERIOD: 0.05
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  AGENTS:
  - agent: r1
    SIMULATED: 0
    BEHAVIOR: unicycle
    CONTROLLER: go_to_goal
    INITIAL: {x: 1, y: 2, theta: 0}
    ROBOT: )" + robot + R"(
    goal: [3, 2]
)";
}
}  // namespace

TEST(RealAgentOnItsRobot, GoToGoalDrivesTheFirmwareAndReadsItsOdometry) {
  RobotBench robot("real_agent");
  const std::string config = temp_path("real.yaml"), record = temp_path("real.csv");
  std::ofstream(config) << real_world("{serial: " + robot.port() + ", max_linear_speed: 0.3, frame_timeout: 2}");
  // The firmware runs in simavr at real time at best, and falls behind on a busy machine: the
  // agent runs until the robot has driven 0.45 m (or a deadline far beyond the 1.5 s it takes
  // at 0.3 m/s), not for a fixed time in which a slowed robot would get less far.
  Process agent({std::string(ASCARI_BIN_DIR) + "/ascari-agent", config, "--agent", "r1", "--record", record});
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  const auto drove = [&] {
    const std::vector<MotorSample> samples = robot.samples();
    return !samples.empty() && samples.back().x >= 0.45;
  };
  while (!drove() && agent.running() && std::chrono::steady_clock::now() < give_up)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));  // polling the motor report
  agent.send(SIGTERM);
  const ProcessResult r = agent.wait(std::chrono::seconds(10));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_TRUE(drove()) << "the robot did not drive 0.45 m toward the goal within 30 s";

  std::istringstream lines(read_file(record));
  std::string line;
  std::getline(lines, line);
  ASSERT_EQ(line, "t,x,y,theta,v,w");
  std::vector<std::vector<double>> rows;
  while (std::getline(lines, line)) {
    std::vector<double>& row = rows.emplace_back();
    std::istringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) row.push_back(std::stod(cell));
  }
  ASSERT_GT(rows.size(), 10u);
  for (std::size_t k = 0; k < rows.size(); ++k) EXPECT_NEAR(rows[k][0], 0.05 * static_cast<double>(k), 1e-9) << "a row per control step";
  // Odometry starts at the INITIAL pose and follows the commands: straight on toward the goal.
  // The agent read back what the robot drove (less what it drove since the last report).
  EXPECT_NEAR(rows.front()[1], 1.0, 1e-6);
  EXPECT_NEAR(rows.front()[2], 2.0, 1e-6);
  const double travelled = rows.back()[1] - 1.0;
  EXPECT_GT(travelled, 0.3) << "the agent's states follow the robot's odometry toward the goal";
  EXPECT_NEAR(rows.back()[2], 2.0, 0.02);
  EXPECT_GT(rows[10][4], 0.25) << "go_to_goal asks for v = k_v * distance, capped by the law's v_max";

  // At most max_linear_speed, on the robot's own clock (simulated time, whatever the load):
  // the motors' mean wheel speed, to a step of duty (0.5 m/s / 255), and the distance the
  // odometry gave for the time the motors turned.
  const std::vector<MotorSample> driven = robot.samples();
  double driving_time = 0;
  for (std::size_t k = 0; k < driven.size(); ++k) {
    const double v = (driven[k].left_speed + driven[k].right_speed) / 2;
    EXPECT_LE(v, 0.3 + 0.5 / 255) << "at t = " << driven[k].t;
    if (v != 0 && k + 1 < driven.size()) driving_time += driven[k + 1].t - driven[k].t;  // a sample lasts until the next
  }
  EXPECT_LE(travelled, 0.3 * driving_time + 0.01) << "no faster than its limit: " << travelled << " m in " << driving_time << " s";

  // The motors turned forward while the agent ran, and stopped when it ended.
  const std::vector<MotorSample> samples = robot.samples();
  EXPECT_TRUE(std::any_of(samples.begin(), samples.end(), [](const MotorSample& s) { return s.left_pwm > 0 && s.right_pwm > 0; }));
  EXPECT_TRUE(robot.wait_for([](const MotorSample& s) { return s.left_pwm == 0 && s.right_pwm == 0; }));
}

TEST(RealAgentOnItsRobot, RobotKeysAreCheckedAtTheirPlace) {
  const auto error_of = [](const std::string& robot) {
    const std::string config = temp_path("robot_keys.yaml");
    std::ofstream(config) << real_world(robot);
    Process agent({std::string(ASCARI_BIN_DIR) + "/ascari-agent", config, "--agent", "r1"});
    const ProcessResult r = agent.wait(std::chrono::seconds(10));
    EXPECT_NE(r.exit_code, 0);
    return r.err;
  };
  const std::string misspelt = error_of("{serial: /dev/null, frame_timeuot: 2}");
  EXPECT_NE(misspelt.find("robot_keys.yaml:16:47: ROBOT of agent 'r1'"), std::string::npos) << misspelt;
  EXPECT_NE(misspelt.find("unknown key 'frame_timeuot' (known: serial, baud, frame_timeout, "), std::string::npos) << misspelt;
  const std::string negative = error_of("{serial: /dev/null, frame_timeout: -1}");
  EXPECT_NE(negative.find("frame_timeout must be positive"), std::string::npos) << negative;
}
