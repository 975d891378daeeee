#include "serial_robot.hpp"

#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/serial_port.hpp>
#include <boost/asio/write.hpp>

#include <termios.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <condition_variable>
#include <future>
#include <mutex>
#include <thread>
#include <vector>

namespace ascari {

namespace asio = boost::asio;
namespace wire = serial;
using std::chrono::milliseconds;

namespace {

std::string ms(milliseconds t) { return std::to_string(t.count()) + " ms"; }

void require_positive(double value, const char* key) {
  if (!(std::isfinite(value) && value > 0))
    throw std::invalid_argument("ROBOT: " + std::string(key) + " must be a positive number, not " + std::to_string(value));
}

SerialErrorCounts robot_counts(const wire::Status& s) {
  SerialErrorCounts c;
  c.frames_ok = s.frames_ok;
  c.crc_errors = s.crc_errors;
  c.length_errors = s.length_errors;
  c.type_errors = s.type_errors;
  c.version_errors = s.version_errors;
  c.value_errors = s.value_errors;
  return c;
}

}  // namespace

void SerialRobotConfig::validate() const {
  if (serial.empty()) throw std::invalid_argument("ROBOT: serial (the device, e.g. /dev/ttyACM0) is required");
  if (baud == 0) throw std::invalid_argument("ROBOT: baud must be a positive whole number");
  require_positive(wheel_base, "wheel_base");
  require_positive(max_wheel_speed, "max_wheel_speed");
  require_positive(max_linear_speed, "max_linear_speed");
  require_positive(max_angular_speed, "max_angular_speed");
  require_positive(max_linear_acceleration, "max_linear_acceleration");
  require_positive(max_angular_acceleration, "max_angular_acceleration");
  require_positive(command_horizon, "command_horizon");
  if (command_horizon >= wire::watchdog_ms / 1000.0)
    throw std::invalid_argument("ROBOT: command_horizon " + std::to_string(command_horizon) +
                                " s is not shorter than the robot's watchdog (" + std::to_string(wire::watchdog_ms) +
                                " ms): the robot would stop between commands");
  if (connect_timeout <= milliseconds(0) || frame_timeout <= milliseconds(0))
    throw std::invalid_argument("ROBOT: connect_timeout and frame_timeout must be positive");
}

Accelerations accelerations_towards(double v_target, double w_target, double v_now, double w_now,
                                    const SerialRobotConfig& limits) {
  const auto toward = [&](double target, double now, double max_speed, double max_acceleration) {
    const double reached = std::clamp(target, -max_speed, max_speed);
    return std::clamp((reached - now) / limits.command_horizon, -max_acceleration, max_acceleration);
  };
  return {toward(v_target, v_now, limits.max_linear_speed, limits.max_linear_acceleration),
          toward(w_target, w_now, limits.max_angular_speed, limits.max_angular_acceleration)};
}

// The port, the thread that reads it, and what was read. Everything below `mutex` is guarded
// by it; the io thread is the only one that touches `port`.
struct SerialRobot::Link {
  explicit Link(const SerialRobotConfig& config) : device(config.serial), frame_timeout(config.frame_timeout) {
    try {
      port.open(device);
    } catch (const boost::system::system_error& e) {
      const bool not_a_tty = e.code() == boost::system::errc::inappropriate_io_control_operation;
      throw SerialRobotError(device, "cannot open serial device " + device + ": " +
                                         (not_a_tty ? "it is not a serial port (" + e.code().message() + ")"
                                                    : e.code().message()));
    }
    try {
      port.set_option(asio::serial_port::baud_rate(config.baud));
      port.set_option(asio::serial_port::character_size(8));
      port.set_option(asio::serial_port::parity(asio::serial_port::parity::none));
      port.set_option(asio::serial_port::stop_bits(asio::serial_port::stop_bits::one));
      port.set_option(asio::serial_port::flow_control(asio::serial_port::flow_control::none));
    } catch (const boost::system::system_error& e) {
      throw SerialRobotError(device, "cannot set " + device + " to " + std::to_string(config.baud) +
                                         " baud, 8N1: " + e.code().message());
    }
    // Whatever waited in the driver's buffers belongs to an earlier session.
    ::tcflush(port.native_handle(), TCIOFLUSH);
    read_more();
    thread = std::thread([this] { io.run(); });
  }

  ~Link() {
    io.stop();
    thread.join();
  }

  void read_more() {
    port.async_read_some(asio::buffer(buffer), [this](const boost::system::error_code& error, std::size_t n) {
      if (error) {
        // An unplugged USB adapter reads as EIO; a pty whose robot went away, as end of file.
        if (error != asio::error::operation_aborted)
          fail("reading " + device + " failed: " + error.message() + "; was the robot unplugged?");
        return;
      }
      take(n);
      read_more();
    });
  }

  void take(std::size_t n) {
    const auto now = SerialClock::now();
    std::lock_guard lock(mutex);
    for (std::size_t k = 0; k < n; ++k) {
      ++unframed;
      const wire::ReadResult result = reader.push(buffer[k]);
      if (result == wire::ReadResult::none) continue;
      if (result == wire::ReadResult::frame)
        on_frame(now);
      else
        count(result);
      unframed = 0;
    }
    received += n;
    changed.notify_all();
  }

  void count(wire::ReadResult result) {
    errors.garbage_bytes += unframed;
    switch (result) {
      case wire::ReadResult::crc_error: ++errors.crc_errors; break;
      case wire::ReadResult::length_error: ++errors.length_errors; break;
      case wire::ReadResult::type_error: ++errors.type_errors; break;
      case wire::ReadResult::version_error:
        ++errors.version_errors;
        other_version = reader.frame().version;
        break;
      case wire::ReadResult::none:
      case wire::ReadResult::frame: break;
    }
  }

  void on_frame(SerialClock::time_point now) {
    const wire::Frame& f = reader.frame();
    ++errors.frames_ok;
    last_valid = now;
    if (f.type == static_cast<std::uint8_t>(wire::FrameType::odometry)) {
      const wire::Odometry o = wire::Odometry::read(f.payload);
      odometry = RobotOdometry{now, o.time_ms, o.x, o.y, o.theta, o.v, o.w, o.left_speed, o.right_speed};
      ++odometry_count;
    } else {
      const wire::Status s = wire::Status::read(f.payload);
      RobotStatus r;
      r.received = now;
      r.robot_time_ms = s.time_ms;
      r.enabled = s.flags & wire::status_enabled;
      r.configured = s.flags & wire::status_configured;
      r.watchdog_stopped = s.flags & wire::status_watchdog_stopped;
      r.saturated = s.flags & wire::status_saturated;
      if (s.battery_mv > 0) r.battery_volts = s.battery_mv / 1000.0;
      r.watchdog_trips = s.watchdog_trips;
      r.robot_errors = robot_counts(s);
      status = r;
      ack_seq = s.ack_seq;
      ++status_count;
    }
  }

  // The first failure ends the link for good: every later call reports it.
  void fail(const std::string& message) {
    std::lock_guard lock(mutex);
    if (failure.empty()) failure = message;
    changed.notify_all();
  }

  // Why no valid frame came: one sentence for the handshake and for a robot gone silent.
  std::string silence(milliseconds waited) const {
    if (errors.version_errors >= 2 && errors.frames_ok == 0)
      return "the robot on " + device + " speaks serial protocol version " + std::to_string(other_version) +
             ", this host speaks " + std::to_string(wire::protocol_version) +
             "; flash the firmware built from this ASCARI (docs/hardware.md)";
    std::string seen = received == 0 ? "nothing received"
                                     : std::to_string(received) + " bytes received, " + std::to_string(errors.frames_ok) +
                                           " valid frames, " + std::to_string(errors.crc_errors) + " bad CRC, " +
                                           std::to_string(errors.length_errors) + " bad length, " +
                                           std::to_string(errors.type_errors) + " unknown type";
    return "no valid frame from " + device + " in " + ms(waited) + "; check the baud rate and the cable (" + seen + ")";
  }

  void throw_if_failed() const {
    if (!failure.empty()) throw SerialRobotError(device, failure);
  }

  // Waits (lock held) until `ready` or a failure, at most `timeout`; throws on a failure.
  template <class Ready>
  bool wait(std::unique_lock<std::mutex>& lock, milliseconds timeout, Ready ready) const {
    changed.wait_for(lock, timeout, [&] { return !failure.empty() || ready(); });
    throw_if_failed();
    return ready();
  }

  // Throws when the newest valid frame is older than frame_timeout.
  void check_alive(SerialClock::time_point now) const {
    if (!last_valid || now - *last_valid > frame_timeout) throw SerialRobotError(device, silence(frame_timeout));
  }

  // One write in flight at a time (callers wait for it), done by the io thread.
  void send(const std::uint8_t* bytes, std::size_t size) {
    {
      std::lock_guard lock(mutex);
      throw_if_failed();
    }
    auto data = std::make_shared<std::vector<std::uint8_t>>(bytes, bytes + size);
    auto done = std::make_shared<std::promise<boost::system::error_code>>();
    std::future<boost::system::error_code> result = done->get_future();
    asio::post(io, [this, data, done] {
      asio::async_write(port, asio::buffer(*data),
                        [data, done](const boost::system::error_code& error, std::size_t) { done->set_value(error); });
    });
    if (result.wait_for(frame_timeout) == std::future_status::timeout) {
      asio::post(io, [this] { port.cancel(); });
      fail("writing to " + device + " timed out after " + ms(frame_timeout) + " (is the port blocked by flow control?)");
    } else if (const boost::system::error_code error = result.get()) {
      fail("writing to " + device + " failed: " + error.message() + "; was the robot unplugged?");
    }
    std::lock_guard lock(mutex);
    throw_if_failed();
  }

  template <class Payload>
  std::uint8_t send(const Payload& payload) {
    std::uint8_t bytes[wire::max_encoded];
    const std::uint8_t seq = next_seq++;
    send(bytes, wire::encode(payload, seq, bytes));
    return seq;
  }

  const std::string device;
  const milliseconds frame_timeout;
  asio::io_context io;
  asio::serial_port port{io};
  std::array<std::uint8_t, 256> buffer{};
  std::thread thread;
  std::uint8_t next_seq = 0;  // used by the caller's thread only

  mutable std::mutex mutex;
  mutable std::condition_variable changed;
  wire::FrameReader reader{wire::Receiver::host};
  std::optional<RobotOdometry> odometry;
  std::optional<RobotStatus> status;
  std::uint64_t odometry_count = 0, status_count = 0;
  std::uint8_t ack_seq = 0;
  std::optional<SerialClock::time_point> last_valid;
  SerialErrorCounts errors;
  std::uint64_t received = 0;  // bytes
  std::uint64_t unframed = 0;  // bytes since the last frame boundary
  int other_version = -1;
  std::string failure;
};

SerialRobot::SerialRobot(SerialRobotConfig config) : config_(std::move(config)) {
  config_.validate();
  link_ = std::make_unique<Link>(config_);
  // The robot may still be booting (the Uno resets on open): repeat until it answers.
  const auto deadline = SerialClock::now() + config_.connect_timeout;
  send_acknowledged(wire::Stop{}, "stop", config_.connect_timeout);
  const wire::Limits limits{static_cast<float>(config_.wheel_base),
                            static_cast<float>(config_.max_wheel_speed),
                            static_cast<float>(config_.max_linear_speed),
                            static_cast<float>(config_.max_angular_speed),
                            static_cast<float>(config_.max_linear_acceleration),
                            static_cast<float>(config_.max_angular_acceleration)};
  send_acknowledged(limits, "its limits",
                    std::max(milliseconds(1), std::chrono::duration_cast<milliseconds>(deadline - SerialClock::now())));
}

SerialRobot::~SerialRobot() {
  try {
    link_->send(wire::Stop{});
  } catch (const SerialRobotError&) {
    // The link is already gone: the robot's watchdog stops it.
  }
}

template <class Payload>
void SerialRobot::send_acknowledged(const Payload& payload, const char* what, milliseconds timeout) {
  // Control frames are idempotent: resend until one is acknowledged, in case a byte was lost.
  const milliseconds resend(100);
  const auto deadline = SerialClock::now() + timeout;
  while (true) {
    std::uint64_t statuses;
    {
      std::lock_guard lock(link_->mutex);
      statuses = link_->status_count;
    }
    const std::uint8_t seq = link_->send(payload);
    std::unique_lock lock(link_->mutex);
    const auto left = std::chrono::duration_cast<milliseconds>(deadline - SerialClock::now());
    if (link_->wait(lock, std::min(resend, std::max(left, milliseconds(0))),
                    [&] { return link_->status_count > statuses && link_->ack_seq == seq; }))
      return;
    if (SerialClock::now() >= deadline) {
      if (link_->errors.frames_ok == 0) throw SerialRobotError(device(), link_->silence(timeout));
      throw SerialRobotError(device(), "the robot on " + device() + " did not acknowledge " + what + " in " + ms(timeout) +
                                           " (its frames arrive: is it running this ASCARI's firmware?)");
    }
  }
}

void SerialRobot::enable() {
  send_acknowledged(wire::Enable{}, "enable", config_.frame_timeout);
  sent_.reset();
}

void SerialRobot::stop() {
  send_acknowledged(wire::Stop{}, "stop", config_.frame_timeout);
  sent_.reset();
}

void SerialRobot::set_pose(double x, double y, double theta) {
  send_acknowledged(wire::Pose{static_cast<float>(x), static_cast<float>(y), static_cast<float>(theta)}, "set_pose",
                    config_.frame_timeout);
}

void SerialRobot::command_accelerations(double linear, double angular) {
  link_->send(wire::Command{static_cast<float>(linear), static_cast<float>(angular)});
}

void SerialRobot::command_velocities(double v, double w) {
  const auto now = SerialClock::now();
  const RobotOdometry latest = odometry();
  // Start from whichever is newer: the robot's report, or our prediction when the last command
  // left; then advance it to now with the accelerations in force since.
  double v_now = latest.v, w_now = latest.w;
  Accelerations held{};
  SerialClock::time_point since = latest.received;
  if (sent_) {
    held = sent_->accelerations;
    if (sent_->at > latest.received) {
      v_now = sent_->v;
      w_now = sent_->w;
      since = sent_->at;
    }
  }
  const double elapsed = std::chrono::duration<double>(now - since).count();
  v_now = std::clamp(v_now + held.linear * elapsed, -config_.max_linear_speed, config_.max_linear_speed);
  w_now = std::clamp(w_now + held.angular * elapsed, -config_.max_angular_speed, config_.max_angular_speed);
  const Accelerations a = accelerations_towards(v, w, v_now, w_now, config_);
  command_accelerations(a.linear, a.angular);
  sent_ = SentCommand{now, v_now, w_now, a};
}

RobotOdometry SerialRobot::odometry() const {
  std::unique_lock lock(link_->mutex);
  if (!link_->wait(lock, config_.frame_timeout, [&] { return link_->odometry.has_value(); }))
    throw SerialRobotError(device(), link_->silence(config_.frame_timeout));
  link_->check_alive(SerialClock::now());
  return *link_->odometry;
}

RobotStatus SerialRobot::status() const {
  std::unique_lock lock(link_->mutex);
  if (!link_->wait(lock, config_.frame_timeout, [&] { return link_->status.has_value(); }))
    throw SerialRobotError(device(), link_->silence(config_.frame_timeout));
  link_->check_alive(SerialClock::now());
  return *link_->status;
}

RobotOdometry SerialRobot::next_odometry() const {
  std::unique_lock lock(link_->mutex);
  const std::uint64_t seen = link_->odometry_count;
  if (!link_->wait(lock, config_.frame_timeout, [&] { return link_->odometry_count > seen; }))
    throw SerialRobotError(device(), link_->silence(config_.frame_timeout));
  return *link_->odometry;
}

SerialErrorCounts SerialRobot::host_errors() const {
  std::lock_guard lock(link_->mutex);
  return link_->errors;
}

}  // namespace ascari
