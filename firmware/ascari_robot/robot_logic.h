// What the robot does with the frames it receives, as plain C++ with no Arduino in it, so that
// the same class runs on the Uno and in the host's unit tests. The sketch (ascari_robot.ino) is
// the thin shell around it: it feeds bytes and the clock in, and writes the motor outputs.
//
// The robot is a differential drive. Commands are accelerations (the paper's actuation); every
// control period they are integrated into the linear and angular speed, within the limits the
// host configured, and the speeds become the two wheel speeds and their PWM duty.
#pragma once

#include "ascari_serial_protocol.h"

namespace ascari {
namespace serial {

// One motor as an H-bridge sees it: duty 0..255 and a direction (+1 forward, -1 backward,
// 0 stopped, both inputs low).
struct MotorOutput {
  uint8_t duty;
  int8_t direction;
};

class RobotLogic {
public:
  // A frame the FrameReader accepted, received at `now_ms`. Returns whether the host waits for
  // a status frame in answer (every frame but a command).
  bool handle(const Frame& frame, uint32_t now_ms) {
    const bool answer = frame.type != static_cast<uint8_t>(FrameType::command);
    if (!apply(frame)) {
      ++status_.value_errors;
      return answer;
    }
    ++status_.frames_ok;
    status_.ack_seq = frame.seq;
    last_frame_ms_ = now_ms;
    return answer;
  }

  // What the reader rejected, for the status frame's counters.
  void count(ReadResult result) {
    switch (result) {
      case ReadResult::crc_error: ++status_.crc_errors; break;
      case ReadResult::length_error: ++status_.length_errors; break;
      case ReadResult::type_error: ++status_.type_errors; break;
      case ReadResult::version_error: ++status_.version_errors; break;
      case ReadResult::none:
      case ReadResult::frame: break;
    }
  }

  // Call as often as possible: stops the motors `watchdog_ms` after the last valid frame.
  // Returns true when it has just stopped them.
  bool check_watchdog(uint32_t now_ms) {
    if (!enabled() || (status_.flags & status_watchdog_stopped) || now_ms - last_frame_ms_ < watchdog_ms)
      return false;
    halt();
    status_.flags |= status_watchdog_stopped;
    ++status_.watchdog_trips;
    return true;
  }

  // Integrates the held accelerations over dt seconds (one control period) into the speeds.
  void step(float dt) {
    if (!enabled() || (status_.flags & status_watchdog_stopped)) return;
    v_ = clip(v_ + a_ * dt, limits_.max_linear_speed);
    w_ = clip(w_ + alpha_ * dt, limits_.max_angular_speed);
    // A turn the wheels cannot follow is slowed down as a whole, keeping its curvature.
    const float half = w_ * limits_.wheel_base / 2;
    const float fastest = fabsf(v_) + fabsf(half);
    if (fastest > limits_.max_wheel_speed) {
      const float k = limits_.max_wheel_speed / fastest;
      v_ *= k;
      w_ *= k;
      status_.flags |= status_saturated;
    }
  }

  // Dead reckoning over dt seconds from two wheel speeds (m/s). The sketch passes the speeds it
  // commands; a robot with encoders passes the measured ones instead.
  void integrate_odometry(float left, float right, float dt) {
    const float v = (left + right) / 2, w = (right - left) / limits_.wheel_base;
    const float heading = pose_.theta + w * dt / 2;  // midpoint: exact for arcs to second order
    pose_.x += v * dt * cosf(heading);
    pose_.y += v * dt * sinf(heading);
    pose_.theta = wrap_angle(pose_.theta + w * dt);
    odometry_v_ = v;
    odometry_w_ = w;
    odometry_left_ = left;
    odometry_right_ = right;
  }

  // Commanded wheel surface speeds, m/s.
  float left_speed() const { return v_ - w_ * limits_.wheel_base / 2; }
  float right_speed() const { return v_ + w_ * limits_.wheel_base / 2; }
  MotorOutput left_motor() const { return motor(left_speed()); }
  MotorOutput right_motor() const { return motor(right_speed()); }

  Odometry odometry(uint32_t now_ms) const {
    Odometry o;
    o.time_ms = now_ms;
    o.x = pose_.x;
    o.y = pose_.y;
    o.theta = pose_.theta;
    o.v = odometry_v_;
    o.w = odometry_w_;
    o.left_speed = odometry_left_;
    o.right_speed = odometry_right_;
    return o;
  }

  Status status(uint32_t now_ms, uint16_t battery_mv) const {
    Status s = status_;
    s.time_ms = now_ms;
    s.battery_mv = battery_mv;
    return s;
  }

  bool enabled() const { return status_.flags & status_enabled; }

private:
  // False when the frame's values are refused; then nothing changes.
  bool apply(const Frame& frame) {
    switch (static_cast<FrameType>(frame.type)) {
      case FrameType::command: {
        const Command c = Command::read(frame.payload);
        if (!isfinite(c.linear_acceleration) || !isfinite(c.angular_acceleration)) return false;
        if (!enabled()) return true;  // valid, and ignored until enable
        status_.flags &= ~(status_watchdog_stopped | status_saturated);
        a_ = clip(c.linear_acceleration, limits_.max_linear_acceleration);
        alpha_ = clip(c.angular_acceleration, limits_.max_angular_acceleration);
        return true;
      }
      case FrameType::enable:
        if (!(status_.flags & status_configured)) return false;
        if (!enabled()) halt();  // start from rest
        status_.flags |= status_enabled;
        status_.flags &= ~status_watchdog_stopped;
        return true;
      case FrameType::stop:
        halt();
        status_.flags &= ~(status_enabled | status_watchdog_stopped);
        return true;
      case FrameType::configure: {
        const Limits l = Limits::read(frame.payload);
        if (!l.valid()) return false;
        limits_ = l;
        status_.flags |= status_configured;
        v_ = clip(v_, limits_.max_linear_speed);
        w_ = clip(w_, limits_.max_angular_speed);
        return true;
      }
      case FrameType::set_pose: {
        const Pose p = Pose::read(frame.payload);
        if (!isfinite(p.x) || !isfinite(p.y) || !isfinite(p.theta)) return false;
        pose_ = p;
        pose_.theta = wrap_angle(p.theta);
        return true;
      }
      default: return false;  // the reader passes only host -> robot types
    }
  }

  void halt() { v_ = w_ = a_ = alpha_ = 0; }

  // |x| <= limit, counting the clip in the saturated flag.
  float clip(float x, float limit) {
    if (x > limit) {
      status_.flags |= status_saturated;
      return limit;
    }
    if (x < -limit) {
      status_.flags |= status_saturated;
      return -limit;
    }
    return x;
  }

  MotorOutput motor(float speed) const {
    MotorOutput m;
    const float duty = fabsf(speed) / limits_.max_wheel_speed * 255 + 0.5f;
    m.duty = duty >= 255 ? 255 : static_cast<uint8_t>(duty);
    m.direction = m.duty == 0 ? 0 : (speed > 0 ? 1 : -1);
    return m;
  }

  static float wrap_angle(float a) {
    const float pi = 3.14159265f;
    while (a > pi) a -= 2 * pi;
    while (a <= -pi) a += 2 * pi;
    return a;
  }

  Limits limits_ = {1, 1, 0, 0, 0, 0};  // nothing moves until the host configures the robot
  Status status_ = Status();
  Pose pose_ = {0, 0, 0};
  float v_ = 0, w_ = 0, a_ = 0, alpha_ = 0;
  float odometry_v_ = 0, odometry_w_ = 0, odometry_left_ = 0, odometry_right_ = 0;
  uint32_t last_frame_ms_ = 0;
};

}  // namespace serial
}  // namespace ascari
