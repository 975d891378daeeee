#include "robot_bench.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace ascari::test {

RobotBench::RobotBench(const std::string& name)
    : link_(temp_path(name + ".tty")), report_(temp_path(name + ".csv")) {
  runner_ = std::make_unique<Process>(
      std::vector<std::string>{ASCARI_ROBOT_SIM, ASCARI_FIRMWARE_ELF, "--pty-link", link_, "--motors", report_});
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!std::filesystem::exists(link_)) {
    if (std::chrono::steady_clock::now() > deadline) {
      const ProcessResult r = runner_->wait(std::chrono::seconds(1));
      throw std::runtime_error("ascari-robot-sim made no port at " + link_ + ": " + r.err);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

RobotBench::~RobotBench() {
  if (injector_ >= 0) ::close(injector_);
  runner_->send(SIGCONT);  // in case a test left it stopped
  runner_->send(SIGTERM);
  runner_->wait(std::chrono::seconds(5));
}

SerialRobotConfig RobotBench::config() const {
  SerialRobotConfig c;
  c.serial = link_;
  c.connect_timeout = std::chrono::milliseconds(2000);
  // The simulated robot falls silent whenever a busy machine leaves ascari-robot-sim waiting
  // for a core: half a second of that is not the silent robot the driver's default is for.
  c.frame_timeout = std::chrono::milliseconds(2000);
  c.command_horizon = 0.02;  // the tests stream commands every 20 ms, as a CONTROL_PERIOD of 0.02 would
  return c;
}

std::vector<MotorSample> RobotBench::samples() const {
  std::istringstream lines(read_file(report_));
  std::vector<MotorSample> out;
  std::string line;
  std::getline(lines, line);  // the header
  while (std::getline(lines, line)) {
    MotorSample s;
    unsigned long long rx = 0;
    if (std::sscanf(line.c_str(), "%lf,%llu,%d,%d,%d,%d,%d,%d,%lf,%lf,%lf,%lf,%lf", &s.t, &rx, &s.left_pwm,
                    &s.left_in1, &s.left_in2, &s.right_pwm, &s.right_in3, &s.right_in4, &s.left_speed,
                    &s.right_speed, &s.x, &s.y, &s.theta) != 13)
      break;  // a line being written
    s.rx_bytes = rx;
    out.push_back(s);
  }
  return out;
}

bool RobotBench::wait_for(const std::function<bool(const MotorSample&)>& ready, std::chrono::milliseconds timeout) const {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  do {
    const std::vector<MotorSample> all = samples();
    if (!all.empty() && ready(all.back())) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  } while (std::chrono::steady_clock::now() < deadline);
  return false;
}

void RobotBench::inject(const std::vector<std::uint8_t>& bytes) {
  if (injector_ < 0 && (injector_ = ::open(link_.c_str(), O_WRONLY | O_NOCTTY)) < 0)
    throw std::runtime_error("cannot open " + link_);
  if (::write(injector_, bytes.data(), bytes.size()) != static_cast<ssize_t>(bytes.size()))
    throw std::runtime_error("short write to " + link_);
}

}  // namespace ascari::test
