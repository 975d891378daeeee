// A real robot on a serial port: the host side of the protocol in
// firmware/ascari_robot/ascari_serial_protocol.h (docs/serial-protocol.md). It opens the port,
// gives the robot its limits, sends acceleration commands (or velocities, turned into
// accelerations by the rule below), and keeps the latest odometry and status the robot reports.
//
// Every call that waits is bounded: a missing or unplugged device, a robot that stays silent,
// a wrong baud rate or a line of garbage end in a SerialRobotError that names the device and
// what went wrong, never in a hang. When the object goes, it sends the robot a stop.
#pragma once

#include "ascari_serial_protocol.h"

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

namespace ascari {

// An agent's ROBOT entry in the config, e.g.
//   ROBOT: {serial: /dev/ttyACM0, baud: 115200, wheel_base: 0.15, max_wheel_speed: 0.5}
// Every key but `serial` has the default shown.
struct SerialRobotConfig {
  std::string serial;                     // the device, e.g. /dev/ttyACM0
  unsigned baud = serial::default_baud;   // the firmware's rate, 115200
  double wheel_base = 0.15;               // m, between the wheels' contact points
  double max_wheel_speed = 0.5;           // m/s, a wheel's surface speed at full PWM duty
  double max_linear_speed = 0.4;          // m/s
  double max_angular_speed = 4.0;         // rad/s
  double max_linear_acceleration = 1.0;   // m/s^2
  double max_angular_acceleration = 8.0;  // rad/s^2
  // s: a velocity command asks for the acceleration that reaches it in this time; set it to the
  // agent's CONTROL_PERIOD. It must be shorter than the robot's watchdog (0.15 s).
  double command_horizon = 0.1;
  // The Uno resets when its port opens and its bootloader waits about 1.6 s: the first answer
  // may take that long.
  std::chrono::milliseconds connect_timeout{3000};
  // Longer than this without a valid frame (the robot sends 50 a second) is a silent robot.
  std::chrono::milliseconds frame_timeout{500};

  // Throws std::invalid_argument naming the first key that is wrong.
  void validate() const;
};

using SerialClock = std::chrono::steady_clock;

// The robot's latest odometry frame.
struct RobotOdometry {
  SerialClock::time_point received;  // when the host read it
  std::uint32_t robot_time_ms = 0;   // the robot's clock when it sent it
  double x = 0, y = 0, theta = 0;    // m, m, rad (dead reckoning without encoders)
  double v = 0, w = 0;               // m/s, rad/s
  double left_speed = 0, right_speed = 0;  // m/s
};

// What went wrong on one side of the cable since it opened (the robot's counters wrap at 65535).
struct SerialErrorCounts {
  std::uint64_t frames_ok = 0;
  std::uint64_t crc_errors = 0;
  std::uint64_t length_errors = 0;
  std::uint64_t type_errors = 0;
  std::uint64_t version_errors = 0;
  std::uint64_t value_errors = 0;  // robot only: values it refused
  std::uint64_t garbage_bytes = 0;  // host only: bytes that did not end in a valid frame
};

// The robot's latest status frame.
struct RobotStatus {
  SerialClock::time_point received;
  std::uint32_t robot_time_ms = 0;
  bool enabled = false;
  bool configured = false;
  bool watchdog_stopped = false;  // the watchdog stopped the motors; the next command resumes
  bool saturated = false;         // the last command or speed was clipped to a limit
  std::optional<double> battery_volts;  // when the robot measures it
  std::uint64_t watchdog_trips = 0;
  SerialErrorCounts robot_errors;  // what the robot rejected from the host
};

// The link failed: what() is a whole sentence that names the device and what went wrong, e.g.
// "no valid frame from /dev/ttyACM0 in 3000 ms; check the baud rate and the cable".
class SerialRobotError : public std::runtime_error {
public:
  SerialRobotError(const std::string& device, const std::string& message)
      : std::runtime_error(message), device_(device) {}
  const std::string& device() const { return device_; }

private:
  std::string device_;
};

struct Accelerations {
  double linear = 0;   // m/s^2
  double angular = 0;  // rad/s^2
};

// The velocity rule: the accelerations that take the robot from its current speeds to the
// target speeds in `command_horizon` seconds, within the limits. Targets are first clipped to
// the speed limits, then each acceleration (target - current) / horizon to its limit.
Accelerations accelerations_towards(double v_target, double w_target, double v_now, double w_now,
                                    const SerialRobotConfig& limits);

class SerialRobot {
public:
  // Opens the device, stops the robot and sends it its limits, and waits (connect_timeout) for
  // the robot to acknowledge them. The robot is then stopped: enable() it to move.
  explicit SerialRobot(SerialRobotConfig config);
  // Sends a stop if the link still works.
  ~SerialRobot();
  SerialRobot(const SerialRobot&) = delete;
  SerialRobot& operator=(const SerialRobot&) = delete;

  const SerialRobotConfig& config() const { return config_; }
  const std::string& device() const { return config_.serial; }

  // Control frames, each acknowledged by the robot within frame_timeout.
  void enable();
  void stop();  // motors off, speeds to zero; commands are ignored until enable()
  void set_pose(double x, double y, double theta);  // odometry restarts from this pose

  // Commands stream: they are not acknowledged, and must follow each other within the robot's
  // watchdog (0.15 s) or the robot stops.
  void command_accelerations(double linear, double angular);
  // Velocities, turned into accelerations by accelerations_towards() from the speeds in the
  // latest odometry, advanced to now with the accelerations last sent.
  void command_velocities(double v, double w);

  // The latest frames. They wait (frame_timeout) only for the first frame; they throw when the
  // link failed or no valid frame came for frame_timeout.
  RobotOdometry odometry() const;
  RobotStatus status() const;
  // The first odometry frame received after this call (within frame_timeout).
  RobotOdometry next_odometry() const;
  // What the host rejected of the robot's bytes.
  SerialErrorCounts host_errors() const;

private:
  struct Link;
  // The last command and the speeds predicted when it left: where the velocity rule starts
  // from until newer odometry comes.
  struct SentCommand {
    SerialClock::time_point at;
    double v = 0, w = 0;
    Accelerations accelerations;
  };

  template <class Payload>
  void send_acknowledged(const Payload& payload, const char* what, std::chrono::milliseconds timeout);

  SerialRobotConfig config_;
  std::unique_ptr<Link> link_;
  std::optional<SentCommand> sent_;
};

}  // namespace ascari
