#include "serial_agent_io.hpp"

#include <algorithm>
#include <stdexcept>
#include <utility>

namespace ascari {

namespace {

std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  return "[" + s + "]";
}

// The position of each of two names, when `names` is exactly that pair.
bool find_pair(const std::vector<std::string>& names, const char* first, const char* second, std::size_t& i,
               std::size_t& j) {
  if (names.size() != 2) return false;
  const auto a = std::find(names.begin(), names.end(), first), b = std::find(names.begin(), names.end(), second);
  if (a == names.end() || b == names.end()) return false;
  i = static_cast<std::size_t>(a - names.begin());
  j = static_cast<std::size_t>(b - names.begin());
  return true;
}

const std::pair<const char*, double RobotOdometry::*> odometry_fields[] = {
    {"x", &RobotOdometry::x},         {"y", &RobotOdometry::y},
    {"theta", &RobotOdometry::theta}, {"v", &RobotOdometry::v},
    {"w", &RobotOdometry::w},         {"left_speed", &RobotOdometry::left_speed},
    {"right_speed", &RobotOdometry::right_speed}};

}  // namespace

SerialActuator::SerialActuator(const std::vector<std::string>& command_names) {
  if (find_pair(command_names, "v", "w", linear_, angular_)) return;
  velocities_ = false;
  if (find_pair(command_names, "a", "alpha", linear_, angular_)) return;
  throw std::invalid_argument("a real robot takes the control commands [v, w] (velocities) or [a, alpha] "
                              "(accelerations); this behaviour has " + joined(command_names));
}

void SerialActuator::send(SerialRobot& robot, std::span<const double> command) const {
  if (velocities_)
    robot.command_velocities(command[linear_], command[angular_]);
  else
    robot.command_accelerations(command[linear_], command[angular_]);
}

SerialSensor::SerialSensor(const std::vector<std::string>& state_names) {
  for (const std::string& name : state_names) {
    const auto field = std::find_if(std::begin(odometry_fields), std::end(odometry_fields),
                                    [&](const auto& f) { return name == f.first; });
    if (field == std::end(odometry_fields))
      throw std::invalid_argument("state '" + name + "' is not measured by a real robot: its odometry gives x, y, "
                                  "theta, v, w, left_speed, right_speed");
    fields_.push_back(field->second);
  }
}

void SerialSensor::read(const RobotOdometry& odometry, std::span<double> state) const {
  for (std::size_t k = 0; k < fields_.size(); ++k) state[k] = odometry.*fields_[k];
}

}  // namespace ascari
