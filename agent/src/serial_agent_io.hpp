// A control law's commands and states on a real robot: the robot's actuation in place of the
// simulator's integration, and its odometry in place of the simulated state. Names are
// resolved once, when the agent starts; then one call per control step.
#pragma once

#include "serial_robot.hpp"

#include <span>
#include <string>
#include <vector>

namespace ascari {

// The behaviour's control commands, sent to the robot: either the velocities [v, w] (m/s,
// rad/s; turned into accelerations by accelerations_towards()) or the accelerations
// [a, alpha] (m/s^2, rad/s^2), in any order.
class SerialActuator {
public:
  // Throws std::invalid_argument when the names are neither pair.
  explicit SerialActuator(const std::vector<std::string>& command_names);
  void send(SerialRobot& robot, std::span<const double> command) const;
  bool sends_velocities() const { return velocities_; }

private:
  bool velocities_ = true;
  std::size_t linear_ = 0, angular_ = 0;
};

// The behaviour's states, read from the robot's odometry: each one of x, y, theta, v, w,
// left_speed, right_speed.
class SerialSensor {
public:
  // Throws std::invalid_argument naming a state the odometry does not give.
  explicit SerialSensor(const std::vector<std::string>& state_names);
  void read(const RobotOdometry& odometry, std::span<double> state) const;

private:
  std::vector<double RobotOdometry::*> fields_;
};

}  // namespace ascari
