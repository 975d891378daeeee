// The host driver's rules that need no robot: the velocity -> acceleration rule by hand, the
// config checks, and how a behaviour's command and state names map onto a real robot.
#include "serial_agent_io.hpp"
#include "serial_robot.hpp"

#include <gtest/gtest.h>

using namespace ascari;

namespace {

SerialRobotConfig limits() {
  SerialRobotConfig c;  // 0.4 m/s, 4 rad/s, 1 m/s^2, 8 rad/s^2, horizon 0.1 s
  c.serial = "/dev/null";
  return c;
}

std::string invalid_message(const SerialRobotConfig& c) {
  try {
    c.validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "valid";
}

}  // namespace

TEST(SerialVelocityRule, ReachesTheTargetInOneHorizonWithinTheLimits) {
  const SerialRobotConfig c = limits();
  Accelerations a = accelerations_towards(0.2, 0.0, 0.15, 0.0, c);
  EXPECT_DOUBLE_EQ(a.linear, 0.5);  // (0.2 - 0.15) / 0.1
  EXPECT_DOUBLE_EQ(a.angular, 0.0);
  a = accelerations_towards(0.2, -1.0, 0.0, 0.0, c);
  EXPECT_DOUBLE_EQ(a.linear, 1.0);    // 2.0, clipped to max_linear_acceleration
  EXPECT_DOUBLE_EQ(a.angular, -8.0);  // -10, clipped to max_angular_acceleration
  a = accelerations_towards(3.0, 9.0, 0.4, 3.5, c);  // targets clipped to 0.4 m/s, 4 rad/s first
  EXPECT_DOUBLE_EQ(a.linear, 0.0);
  EXPECT_DOUBLE_EQ(a.angular, 5.0);
}

TEST(SerialRobotConfig, RefusesWhatTheRobotCannotDo) {
  EXPECT_EQ(invalid_message(limits()), "valid");
  SerialRobotConfig c = limits();
  c.serial.clear();
  EXPECT_NE(invalid_message(c).find("serial"), std::string::npos);
  c = limits();
  c.wheel_base = -0.1;
  EXPECT_NE(invalid_message(c).find("wheel_base must be a positive number"), std::string::npos);
  c = limits();
  c.command_horizon = 0.2;
  EXPECT_NE(invalid_message(c).find("not shorter than the robot's watchdog"), std::string::npos);
}

TEST(SerialAgentIo, CommandsAreVelocitiesOrAccelerations) {
  EXPECT_TRUE(SerialActuator({"v", "w"}).sends_velocities());
  EXPECT_TRUE(SerialActuator({"w", "v"}).sends_velocities());
  EXPECT_FALSE(SerialActuator({"alpha", "a"}).sends_velocities());
  try {
    SerialActuator({"v", "w", "brake"});
    FAIL() << "three commands accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "a real robot takes the control commands [v, w] (velocities) or [a, alpha] "
                           "(accelerations); this behaviour has [v, w, brake]");
  }
}

TEST(SerialAgentIo, StatesComeFromTheOdometry) {
  RobotOdometry o;
  o.x = 1;
  o.y = 2;
  o.theta = 3;
  o.v = 4;
  o.right_speed = 5;
  const SerialSensor sensor({"theta", "x", "right_speed", "v"});
  std::vector<double> state(4);
  sensor.read(o, state);
  EXPECT_EQ(state, (std::vector<double>{3, 1, 5, 4}));
  EXPECT_THROW(SerialSensor({"x", "battery"}), std::invalid_argument);
}
