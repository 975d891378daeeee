// The serial protocol between an ASCARI host and a robot's microcontroller: the frame types,
// the byte layout of every payload, COBS framing, the CRC and the frame reader. This one header
// is compiled by the firmware (avr-g++, C++11, no standard library) and by the host driver
// (g++, C++20), so the two sides cannot disagree on a byte. docs/serial-protocol.md describes
// the same layout for people.
//
// A frame on the wire: 0x00, COBS(version, type, seq, length, payload..., crc_lo, crc_hi), 0x00.
// COBS removes every zero from the frame, so a zero always marks a frame boundary: after any
// garbage, the next frame is read whole. Numbers are little-endian; reals are IEEE-754 binary32.
#pragma once

#include <math.h>
#include <stdint.h>
#include <string.h>

namespace ascari {
namespace serial {

static_assert(sizeof(float) == 4, "the protocol sends reals as IEEE-754 binary32");

const uint8_t protocol_version = 1;
const uint32_t default_baud = 115200;

// Timing the firmware keeps (and the host relies on).
const uint16_t watchdog_ms = 150;         // motors stop this long after the last valid frame
const uint16_t control_period_ms = 10;    // speeds and odometry are integrated at 100 Hz
const uint16_t odometry_period_ms = 20;   // an odometry frame every 20 ms (50 Hz)
const uint16_t status_period_ms = 100;    // a status frame every 100 ms, and after each control frame

// The top bit of a type says its direction: 0x01..0x7F host -> robot, 0x81..0xFF robot -> host.
enum class FrameType : uint8_t {
  // host -> robot
  command = 0x01,    // accelerations to hold until the next command
  enable = 0x02,     // accept commands (refused until the robot is configured)
  stop = 0x03,       // motors off, speeds to zero, commands refused until enable
  configure = 0x04,  // the robot's limits
  set_pose = 0x05,   // restart odometry from this pose
  // robot -> host
  odometry = 0x81,
  status = 0x82,
};

// Frame layout before COBS: header, payload, CRC-16 of header and payload.
const uint8_t header_size = 4;  // version, type, seq, payload length
const uint8_t crc_size = 2;
const uint8_t max_payload = 32;
const uint8_t max_frame = header_size + max_payload + crc_size;
// COBS adds one byte; a delimiter goes before and after each frame.
const uint8_t max_cobs = max_frame + 1;
const uint8_t max_encoded = max_cobs + 2;

// CRC-16/CCITT-FALSE (polynomial 0x1021, initial 0xFFFF): "123456789" gives 0x29B1.
// Bitwise rather than a table: 512 bytes of table would be a quarter of the Uno's RAM.
inline uint16_t crc16(const uint8_t* data, uint8_t size) {
  uint16_t crc = 0xFFFF;
  for (uint8_t i = 0; i < size; ++i) {
    crc ^= static_cast<uint16_t>(data[i]) << 8;
    for (uint8_t bit = 0; bit < 8; ++bit)
      crc = (crc & 0x8000) ? static_cast<uint16_t>((crc << 1) ^ 0x1021) : static_cast<uint16_t>(crc << 1);
  }
  return crc;
}

// Consistent Overhead Byte Stuffing, for frames of up to 253 bytes (one COBS block): `out`
// receives size + 1 bytes, none of them 0.
static_assert(max_frame <= 253, "a frame must fit one COBS block");
inline uint8_t cobs_encode(const uint8_t* in, uint8_t size, uint8_t* out) {
  uint8_t code_at = 0, o = 1;
  for (uint8_t i = 0; i < size; ++i) {
    if (in[i] != 0) {
      out[o++] = in[i];
      continue;
    }
    out[code_at] = static_cast<uint8_t>(o - code_at);
    code_at = o++;
  }
  out[code_at] = static_cast<uint8_t>(o - code_at);
  return o;
}

// The inverse of cobs_encode; -1 when the input is not COBS (a zero, or a block that runs past
// the end) or decodes to more than `capacity` bytes.
inline int cobs_decode(const uint8_t* in, uint8_t size, uint8_t* out, uint8_t capacity) {
  uint8_t i = 0, o = 0;
  while (i < size) {
    const uint8_t code = in[i++];
    if (code == 0 || code - 1 > size - i || o + code - 1 + (i + code - 1 < size) > capacity) return -1;
    for (uint8_t k = 1; k < code; ++k) out[o++] = in[i++];
    if (i < size) out[o++] = 0;  // each block but the last ended with a zero
  }
  return o;
}

// Little-endian fields.
inline void put_u16(uint8_t* p, uint16_t v) {
  p[0] = static_cast<uint8_t>(v);
  p[1] = static_cast<uint8_t>(v >> 8);
}
inline void put_u32(uint8_t* p, uint32_t v) {
  put_u16(p, static_cast<uint16_t>(v));
  put_u16(p + 2, static_cast<uint16_t>(v >> 16));
}
inline void put_f32(uint8_t* p, float v) {
  uint32_t bits;
  memcpy(&bits, &v, 4);
  put_u32(p, bits);
}
inline uint16_t get_u16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }
inline uint32_t get_u32(const uint8_t* p) {
  return get_u16(p) | (static_cast<uint32_t>(get_u16(p + 2)) << 16);
}
inline float get_f32(const uint8_t* p) {
  const uint32_t bits = get_u32(p);
  float v;
  memcpy(&v, &bits, 4);
  return v;
}

// ---- Payloads: one struct per frame type, with its size and byte layout. ----

// Accelerations the robot integrates into its speeds until the next command.
struct Command {
  static const FrameType type = FrameType::command;
  static const uint8_t size = 8;
  float linear_acceleration;   // m/s^2
  float angular_acceleration;  // rad/s^2
  void write(uint8_t* p) const {
    put_f32(p, linear_acceleration);
    put_f32(p + 4, angular_acceleration);
  }
  static Command read(const uint8_t* p) {
    Command c;
    c.linear_acceleration = get_f32(p);
    c.angular_acceleration = get_f32(p + 4);
    return c;
  }
};

struct Enable {
  static const FrameType type = FrameType::enable;
  static const uint8_t size = 0;
  void write(uint8_t*) const {}
};

struct Stop {
  static const FrameType type = FrameType::stop;
  static const uint8_t size = 0;
  void write(uint8_t*) const {}
};

// The robot's limits. Speeds and accelerations are magnitudes (> 0); max_wheel_speed is the
// wheel's surface speed at full PWM duty, which turns speeds into duty.
struct Limits {
  static const FrameType type = FrameType::configure;
  static const uint8_t size = 24;
  float wheel_base;                // m, between the wheels' contact points
  float max_wheel_speed;           // m/s at 100 % duty
  float max_linear_speed;          // m/s
  float max_angular_speed;         // rad/s
  float max_linear_acceleration;   // m/s^2
  float max_angular_acceleration;  // rad/s^2
  void write(uint8_t* p) const {
    put_f32(p, wheel_base);
    put_f32(p + 4, max_wheel_speed);
    put_f32(p + 8, max_linear_speed);
    put_f32(p + 12, max_angular_speed);
    put_f32(p + 16, max_linear_acceleration);
    put_f32(p + 20, max_angular_acceleration);
  }
  static Limits read(const uint8_t* p) {
    Limits l;
    l.wheel_base = get_f32(p);
    l.max_wheel_speed = get_f32(p + 4);
    l.max_linear_speed = get_f32(p + 8);
    l.max_angular_speed = get_f32(p + 12);
    l.max_linear_acceleration = get_f32(p + 16);
    l.max_angular_acceleration = get_f32(p + 20);
    return l;
  }
  bool valid() const {
    const float all[6] = {wheel_base, max_wheel_speed, max_linear_speed, max_angular_speed, max_linear_acceleration,
                          max_angular_acceleration};
    for (uint8_t i = 0; i < 6; ++i)
      if (!(isfinite(all[i]) && all[i] > 0)) return false;
    return true;
  }
};

struct Pose {
  static const FrameType type = FrameType::set_pose;
  static const uint8_t size = 12;
  float x, y;   // m
  float theta;  // rad
  void write(uint8_t* p) const {
    put_f32(p, x);
    put_f32(p + 4, y);
    put_f32(p + 8, theta);
  }
  static Pose read(const uint8_t* p) {
    Pose pose;
    pose.x = get_f32(p);
    pose.y = get_f32(p + 4);
    pose.theta = get_f32(p + 8);
    return pose;
  }
};

// Where the robot believes it is and how fast it goes. Without encoders these are dead
// reckoning from the wheel speeds it commands.
struct Odometry {
  static const FrameType type = FrameType::odometry;
  static const uint8_t size = 32;
  uint32_t time_ms;               // the robot's clock (millis())
  float x, y, theta;              // m, m, rad in (-pi, pi]
  float v, w;                     // m/s, rad/s
  float left_speed, right_speed;  // m/s, wheel surface speeds
  void write(uint8_t* p) const {
    put_u32(p, time_ms);
    put_f32(p + 4, x);
    put_f32(p + 8, y);
    put_f32(p + 12, theta);
    put_f32(p + 16, v);
    put_f32(p + 20, w);
    put_f32(p + 24, left_speed);
    put_f32(p + 28, right_speed);
  }
  static Odometry read(const uint8_t* p) {
    Odometry o;
    o.time_ms = get_u32(p);
    o.x = get_f32(p + 4);
    o.y = get_f32(p + 8);
    o.theta = get_f32(p + 12);
    o.v = get_f32(p + 16);
    o.w = get_f32(p + 20);
    o.left_speed = get_f32(p + 24);
    o.right_speed = get_f32(p + 28);
    return o;
  }
};

// Status flags.
const uint8_t status_enabled = 1 << 0;
const uint8_t status_configured = 1 << 1;
const uint8_t status_watchdog_stopped = 1 << 2;  // stopped by the watchdog; the next command resumes
const uint8_t status_saturated = 1 << 3;         // the last command or speed was clipped to a limit

// The robot's state and what went wrong on its side of the cable. Counters wrap at 65535.
struct Status {
  static const FrameType type = FrameType::status;
  static const uint8_t size = 22;
  uint32_t time_ms;
  uint8_t flags;
  uint8_t ack_seq;      // seq of the last frame the robot accepted
  uint16_t battery_mv;  // 0: not measured
  uint16_t frames_ok;
  uint16_t crc_errors;
  uint16_t length_errors;   // malformed COBS, too long, or a length that does not fit the type
  uint16_t type_errors;     // a type the robot does not take
  uint16_t version_errors;  // another protocol version
  uint16_t value_errors;    // non-finite numbers, non-positive limits, enable before configure
  uint16_t watchdog_trips;
  void write(uint8_t* p) const {
    put_u32(p, time_ms);
    p[4] = flags;
    p[5] = ack_seq;
    put_u16(p + 6, battery_mv);
    put_u16(p + 8, frames_ok);
    put_u16(p + 10, crc_errors);
    put_u16(p + 12, length_errors);
    put_u16(p + 14, type_errors);
    put_u16(p + 16, version_errors);
    put_u16(p + 18, value_errors);
    put_u16(p + 20, watchdog_trips);
  }
  static Status read(const uint8_t* p) {
    Status s;
    s.time_ms = get_u32(p);
    s.flags = p[4];
    s.ack_seq = p[5];
    s.battery_mv = get_u16(p + 6);
    s.frames_ok = get_u16(p + 8);
    s.crc_errors = get_u16(p + 10);
    s.length_errors = get_u16(p + 12);
    s.type_errors = get_u16(p + 14);
    s.version_errors = get_u16(p + 16);
    s.value_errors = get_u16(p + 18);
    s.watchdog_trips = get_u16(p + 20);
    return s;
  }
};

// The payload size of each known type; -1 for a type this protocol version does not have.
inline int payload_size(uint8_t type) {
  switch (static_cast<FrameType>(type)) {
    case FrameType::command: return Command::size;
    case FrameType::enable: return Enable::size;
    case FrameType::stop: return Stop::size;
    case FrameType::configure: return Limits::size;
    case FrameType::set_pose: return Pose::size;
    case FrameType::odometry: return Odometry::size;
    case FrameType::status: return Status::size;
  }
  return -1;
}

// ---- Writing frames ----

// The frame before COBS into `raw` (max_frame bytes); returns its size. The length byte is
// whatever `size` says: tests use this to build frames that lie.
inline uint8_t write_frame(uint8_t type, uint8_t seq, const uint8_t* payload, uint8_t size, uint8_t* raw) {
  raw[0] = protocol_version;
  raw[1] = type;
  raw[2] = seq;
  raw[3] = size;
  memcpy(raw + header_size, payload, size);
  const uint8_t n = header_size + size;
  put_u16(raw + n, crc16(raw, n));
  return n + crc_size;
}

// A raw frame as it goes on the wire, delimiters included, into `out` (max_encoded bytes).
inline uint8_t wrap_frame(const uint8_t* raw, uint8_t size, uint8_t* out) {
  out[0] = 0;
  const uint8_t n = cobs_encode(raw, size, out + 1);
  out[n + 1] = 0;
  return n + 2;
}

// One payload as it goes on the wire; returns the byte count.
template <class Payload>
uint8_t encode(const Payload& payload, uint8_t seq, uint8_t* out) {
  uint8_t body[max_payload];
  payload.write(body);
  uint8_t raw[max_frame];
  const uint8_t n = write_frame(static_cast<uint8_t>(Payload::type), seq, body, Payload::size, raw);
  return wrap_frame(raw, n, out);
}

// ---- Reading frames ----

enum class ReadResult : uint8_t {
  none,            // no frame ended with this byte
  frame,           // a valid frame: see FrameReader::frame()
  crc_error,
  length_error,
  type_error,      // unknown, or meant for the other end
  version_error,   // CRC right, another protocol version: FrameReader::frame().version says which
};

struct Frame {
  uint8_t version;
  uint8_t type;
  uint8_t seq;
  uint8_t size;
  const uint8_t* payload;
};

// Which end of the cable reads: each takes only the frame types meant for it.
enum class Receiver : uint8_t { robot, host };

// Takes the received bytes one at a time and checks each frame at its closing delimiter:
// COBS, size, CRC, version, length field, type (known, and meant for this receiver), and the
// type's payload size. Bytes beyond the longest frame are dropped until the next delimiter, so
// garbage costs at most the frame it lands in. Uses no heap: about 90 bytes of RAM.
class FrameReader {
public:
  explicit FrameReader(Receiver receiver) : receiver_(receiver), count_(0), overflow_(false) {
    frame_.payload = decoded_ + header_size;
  }

  ReadResult push(uint8_t byte) {
    if (byte != 0) {
      if (count_ < max_cobs)
        encoded_[count_++] = byte;
      else
        overflow_ = true;
      return ReadResult::none;
    }
    if (count_ == 0 && !overflow_) return ReadResult::none;  // between two delimiters
    const ReadResult result = overflow_ ? ReadResult::length_error : check();
    count_ = 0;
    overflow_ = false;
    return result;
  }

  // The last frame read (valid after ReadResult::frame; only `version` after version_error).
  const Frame& frame() const { return frame_; }

private:
  ReadResult check() {
    const int n = cobs_decode(encoded_, count_, decoded_, max_frame);
    if (n < header_size + crc_size) return ReadResult::length_error;
    const uint8_t body = static_cast<uint8_t>(n - crc_size);
    if (crc16(decoded_, body) != get_u16(decoded_ + body)) return ReadResult::crc_error;
    frame_.version = decoded_[0];
    if (frame_.version != protocol_version) return ReadResult::version_error;
    frame_.type = decoded_[1];
    frame_.seq = decoded_[2];
    frame_.size = decoded_[3];
    if (frame_.size != body - header_size) return ReadResult::length_error;
    const int expected = payload_size(frame_.type);
    const bool to_host = frame_.type & 0x80;
    if (expected < 0 || to_host != (receiver_ == Receiver::host)) return ReadResult::type_error;
    if (expected != frame_.size) return ReadResult::length_error;
    return ReadResult::frame;
  }

  Receiver receiver_;
  uint8_t encoded_[max_cobs];
  uint8_t decoded_[max_frame];
  uint8_t count_;
  bool overflow_;
  Frame frame_;
};

}  // namespace serial
}  // namespace ascari
