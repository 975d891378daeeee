// ascari-robot-sim: the robot firmware on a simulated Arduino Uno (simavr), in real time, its
// serial port on a pseudo-terminal, and a report of what its motors do. The host driver talks
// to the pty exactly as to /dev/ttyACM0, so tests, and worlds mixing real and simulated
// robots, run the real firmware and the real driver with no hardware. docs/hardware.md,
// "Running the firmware in simavr", has the command line and the report's columns.
#include "simulated_uno.hpp"

#include "ascari_serial_protocol.h"
#include "l298n_pins.h"

#include <CLI/CLI.hpp>

#include <fcntl.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <stdexcept>
#include <system_error>
#include <thread>

namespace {

using namespace ascari::serial;

volatile std::sig_atomic_t stop_requested = 0;
void request_stop(int) { stop_requested = 1; }

std::system_error os_error(const std::string& what) { return {errno, std::generic_category(), what}; }

double baud_of(speed_t speed) {
  static const std::pair<speed_t, double> rates[] = {
      {B1200, 1200},       {B2400, 2400},       {B4800, 4800},       {B9600, 9600},     {B19200, 19200},
      {B38400, 38400},     {B57600, 57600},     {B115200, 115200},   {B230400, 230400}, {B460800, 460800},
      {B500000, 500000},   {B921600, 921600},   {B1000000, 1000000}, {B2000000, 2000000}};
  for (const auto& [constant, rate] : rates)
    if (constant == speed) return rate;
  return 0;
}

// The robot's end of the cable: a pty whose other end (the slave, /dev/pts/N) the host opens.
// The runner keeps the slave open too, so hosts may come and go; what the robot sends while no
// host listens is dropped once the pty's buffer is full, as a real UART's would be.
class Pty {
public:
  explicit Pty(const std::string& link) : link_(link) {
    termios raw{};
    cfmakeraw(&raw);
    cfsetspeed(&raw, B115200);
    std::array<char, 128> name{};
    if (openpty(&master_, &slave_, name.data(), &raw, nullptr) != 0) throw os_error("openpty");
    name_ = name.data();
    fcntl(master_, F_SETFL, fcntl(master_, F_GETFL) | O_NONBLOCK);
    // Atomically: whoever sees the link finds a working port.
    const std::string temporary = link + ".tmp" + std::to_string(getpid());
    ::unlink(temporary.c_str());
    if (::symlink(name_.c_str(), temporary.c_str()) != 0 || ::rename(temporary.c_str(), link.c_str()) != 0)
      throw os_error("cannot link " + link + " to " + name_);
  }
  ~Pty() {
    ::unlink(link_.c_str());
    ::close(master_);
    ::close(slave_);
  }
  Pty(const Pty&) = delete;
  Pty& operator=(const Pty&) = delete;

  const std::string& name() const { return name_; }

  // What the host wrote, without waiting.
  std::size_t read(std::uint8_t* buffer, std::size_t size) {
    const ssize_t n = ::read(master_, buffer, size);
    return n > 0 ? static_cast<std::size_t>(n) : 0;
  }
  void write(const std::vector<std::uint8_t>& bytes) {
    if (!bytes.empty() && ::write(master_, bytes.data(), bytes.size()) < 0 && errno != EAGAIN)
      throw os_error("writing to " + name_);
  }
  // The rate the host set on its end (the slave's termios, which the master shares).
  double host_baud() const {
    termios t{};
    tcgetattr(master_, &t);
    return baud_of(cfgetospeed(&t));
  }

private:
  std::string link_, name_;
  int master_ = -1, slave_ = -1;
};

// A UART at the wrong rate samples the wrong bits. When the host's rate and the firmware's
// differ by more than 5 % (the usual UART tolerance), every byte that crosses is replaced by
// another, from a fixed pseudo-random sequence.
class BaudMismatch {
public:
  static bool between(double host, double firmware) { return std::abs(host / firmware - 1) > 0.05; }
  void garble(std::uint8_t* bytes, std::size_t size) {
    for (std::size_t k = 0; k < size; ++k) {
      state_ ^= state_ << 13;
      state_ ^= state_ >> 17;
      state_ ^= state_ << 5;
      bytes[k] ^= static_cast<std::uint8_t>((state_ & 0xFF) | 1);
    }
  }

private:
  std::uint32_t state_ = 2463534242u;
};

// What the motors do: an ideal motor turns its wheel at duty / 255 of max_wheel_speed, in the
// direction its inputs select, with no inertia; the base moves as a differential drive. The
// geometry is the one the host configured (the runner reads the configure frames going by).
struct Motor {
  std::uint8_t duty = 0;
  bool forward = false, backward = false;
  bool operator==(const Motor&) const = default;
  double direction() const { return forward == backward ? 0 : (forward ? 1 : -1); }
};

Motor read_motor(const SimulatedUno& uno, const MotorPins& pins) {
  return {uno.duty(pins.enable), uno.high(pins.forward), uno.high(pins.backward)};
}

struct Base {
  double wheel_base = 1, max_wheel_speed = 0;  // until configured: nothing moves
  double x = 0, y = 0, theta = 0;
  double left = 0, right = 0;  // wheel speeds, m/s
  FrameReader host_frames{Receiver::robot};

  // A byte on its way to the robot: the configure frames among them give the geometry.
  void watch(std::uint8_t byte) {
    if (host_frames.push(byte) != ReadResult::frame ||
        host_frames.frame().type != static_cast<std::uint8_t>(FrameType::configure))
      return;
    const Limits limits = Limits::read(host_frames.frame().payload);
    if (!limits.valid()) return;
    wheel_base = limits.wheel_base;
    max_wheel_speed = limits.max_wheel_speed;
  }

  void drive(const Motor& l, const Motor& r, double dt) {
    left = l.direction() * l.duty / 255.0 * max_wheel_speed;
    right = r.direction() * r.duty / 255.0 * max_wheel_speed;
    const double v = (left + right) / 2, w = (right - left) / wheel_base;
    x += v * dt * std::cos(theta + w * dt / 2);
    y += v * dt * std::sin(theta + w * dt / 2);
    theta = std::remainder(theta + w * dt, 2 * M_PI);
  }
};

void report_header(std::FILE* out) {
  std::fputs("t,rx_bytes,left_pwm,left_in1,left_in2,right_pwm,right_in3,right_in4,left_speed,right_speed,x,y,theta\n",
             out);
  std::fflush(out);
}

void report(std::FILE* out, double t, std::uint64_t rx_bytes, const Motor& l, const Motor& r, const Base& base) {
  std::fprintf(out, "%.4f,%llu,%u,%d,%d,%u,%d,%d,%.4f,%.4f,%.5f,%.5f,%.5f\n", t,
               static_cast<unsigned long long>(rx_bytes), l.duty, l.forward, l.backward, r.duty, r.forward, r.backward,
               base.left, base.right, base.x, base.y, base.theta);
  std::fflush(out);
}

int run(const std::string& elf, const std::string& link, std::FILE* out, double period, double duration) {
  SimulatedUno uno(elf);
  Pty pty(link);
  std::cerr << "ascari-robot-sim: " << elf << " on " << pty.name() << " (" << link << ")\n";
  report_header(out);

  BaudMismatch line;
  Base base;
  Motor left, right;
  std::uint64_t rx_bytes = 0;
  double next_report = 0;
  const double step = 200e-6;  // simulated seconds between two looks at the pty and the pins
  const auto start = std::chrono::steady_clock::now();
  std::array<std::uint8_t, 256> buffer;
  while (!stop_requested && (duration <= 0 || uno.time() < duration)) {
    if (uno.waiting() < buffer.size()) {
      const std::size_t n = pty.read(buffer.data(), buffer.size());
      if (n > 0 && BaudMismatch::between(pty.host_baud(), uno.baud())) line.garble(buffer.data(), n);
      for (std::size_t k = 0; k < n; ++k) {
        uno.receive(buffer[k]);
        base.watch(buffer[k]);
      }
    }
    const double t = uno.time();
    uno.run_until(t + step);
    std::vector<std::uint8_t> sent = uno.take_sent();
    if (!sent.empty() && BaudMismatch::between(pty.host_baud(), uno.baud())) line.garble(sent.data(), sent.size());
    pty.write(sent);

    const Motor l = read_motor(uno, left_motor_pins), r = read_motor(uno, right_motor_pins);
    base.drive(l, r, uno.time() - t);
    if (l != left || r != right || uno.received() != rx_bytes || uno.time() >= next_report) {
      left = l;
      right = r;
      rx_bytes = uno.received();
      report(out, uno.time(), rx_bytes, left, right, base);
      while (next_report <= uno.time()) next_report += period;
    }
    std::this_thread::sleep_until(start + std::chrono::duration<double>(uno.time()));
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Runs the ASCARI robot firmware on a simulated Arduino Uno (simavr, ATmega328P at 16 MHz) in real "
               "time, its serial port on a pty, and reports what its motors do (CSV, one line per change)."};
  std::string elf, link, motors;
  double period = 0.1, duration = 0;
  app.add_option("FIRMWARE", elf, "the firmware .elf (build/firmware/ascari_robot.elf)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--pty-link", link, "make PATH a symlink to the robot's serial port once it is ready")->required();
  app.add_option("--motors", motors, "write the motor report to FILE (default: standard output)");
  app.add_option("--period", period, "seconds between report lines while nothing changes")
      ->default_str("0.1")
      ->check(CLI::PositiveNumber);
  app.add_option("--duration", duration, "stop after this many simulated seconds (default: at SIGINT or SIGTERM)")
      ->check(CLI::PositiveNumber);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
  std::FILE* out = stdout;
  if (!motors.empty() && !(out = std::fopen(motors.c_str(), "w"))) {
    std::cerr << "ascari-robot-sim: cannot write " << motors << "\n";
    return 1;
  }
  try {
    const int status = run(elf, link, out, period, duration);
    if (out != stdout) std::fclose(out);
    return status;
  } catch (const std::exception& e) {
    std::cerr << "ascari-robot-sim: " << e.what() << "\n";
    return 1;
  }
}
