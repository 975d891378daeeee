// The firmware under test: ascari-robot-sim running the built .elf on a simulated Uno, its
// serial port behind a pty link, and the motor report it writes, read back as samples. Tests
// talk to it through the real host driver (SerialRobot), and may write raw bytes on the same
// port to play a broken host.
#pragma once

#include "process.hpp"
#include "serial_robot.hpp"

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace ascari::test {

// One line of the runner's motor report (docs/hardware.md, "Running the firmware in simavr").
struct MotorSample {
  double t = 0;  // simulated seconds
  std::uint64_t rx_bytes = 0;
  int left_pwm = 0, left_in1 = 0, left_in2 = 0;
  int right_pwm = 0, right_in3 = 0, right_in4 = 0;
  double left_speed = 0, right_speed = 0;
  double x = 0, y = 0, theta = 0;
};

class RobotBench {
public:
  // Starts the runner; returns once its port is there.
  explicit RobotBench(const std::string& name);
  ~RobotBench();

  const std::string& port() const { return link_; }
  // A driver config for this robot (short timeouts: the simulated Uno does not reset on open).
  SerialRobotConfig config() const;
  // Sends a signal to the runner (SIGSTOP: a silent robot; SIGKILL: the cable pulled out).
  void signal(int sig) const { runner_->send(sig); }

  // The report so far.
  std::vector<MotorSample> samples() const;
  // Waits until the newest sample satisfies `ready` (checked every 10 ms); false after `timeout`.
  bool wait_for(const std::function<bool(const MotorSample&)>& ready,
                std::chrono::milliseconds timeout = std::chrono::seconds(2)) const;

  // Bytes written straight onto the robot's port, beside the driver: a host gone wrong.
  void inject(const std::vector<std::uint8_t>& bytes);

private:
  std::string link_, report_;
  std::unique_ptr<Process> runner_;
  int injector_ = -1;
};

}  // namespace ascari::test
