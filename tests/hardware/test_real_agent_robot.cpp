// A real agent on its robot: ascari-agent runs the unchanged go_to_goal control law on an
// agent marked SIMULATED: 0 whose ROBOT is the firmware in simavr (ascari-robot-sim) behind a
// pty. Its commands go over serial, its states come back from the robot's odometry.
#include "robot_bench.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

using namespace ascari;
using namespace ascari::test;

TEST(RealAgentOnItsRobot, GoToGoalDrivesTheFirmwareAndReadsItsOdometry) {
  RobotBench robot("real_agent");
  const std::string config = temp_path("real.yaml"), record = temp_path("real.csv");
  std::ofstream(config) << R"(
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
    ROBOT: {serial: )" << robot.port() << R"(, max_linear_speed: 0.3}
    goal: [3, 2]
)";
  const ProcessResult r = run({std::string(ASCARI_BIN_DIR) + "/ascari-agent", config, "--agent", "r1", "--duration", "2", "--record", record},
                              std::chrono::seconds(20));
  ASSERT_EQ(r.exit_code, 0) << r.err;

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
  ASSERT_EQ(rows.size(), 40u);
  // Odometry starts at the INITIAL pose and follows the commands: straight on toward the goal,
  // at most max_linear_speed.
  EXPECT_NEAR(rows.front()[1], 1.0, 1e-6);
  EXPECT_NEAR(rows.front()[2], 2.0, 1e-6);
  const double travelled = rows.back()[1] - 1.0;
  EXPECT_GT(travelled, 0.3) << "the robot moved toward the goal";
  EXPECT_LT(travelled, 0.3 * 2 + 0.05) << "no faster than its limit";
  EXPECT_NEAR(rows.back()[2], 2.0, 0.02);
  EXPECT_GT(rows[10][4], 0.25) << "go_to_goal asks for v = k_v * distance, capped by the law's v_max";

  // The motors turned forward while the agent ran, and stopped when it ended.
  const std::vector<MotorSample> samples = robot.samples();
  EXPECT_TRUE(std::any_of(samples.begin(), samples.end(), [](const MotorSample& s) { return s.left_pwm > 0 && s.right_pwm > 0; }));
  EXPECT_TRUE(robot.wait_for([](const MotorSample& s) { return s.left_pwm == 0 && s.right_pwm == 0; }));
}
