// The serial protocol header on the host: CRC and COBS against vectors computed by hand (and
// by an independent Python implementation), every payload through the frame reader, every way
// a frame can be wrong, and resynchronisation after random garbage.
#include "ascari_serial_protocol.h"
#include "test_frames.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <optional>
#include <random>
#include <vector>

using namespace ascari::serial;
using namespace ascari::test;

namespace {

Bytes cobs(const Bytes& in) {
  Bytes out(in.size() + 1);
  out.resize(cobs_encode(in.data(), static_cast<std::uint8_t>(in.size()), out.data()));
  return out;
}

std::optional<Bytes> uncobs(const Bytes& in, std::uint8_t capacity = 255) {
  Bytes out(255);
  const int n = cobs_decode(in.data(), static_cast<std::uint8_t>(in.size()), out.data(), capacity);
  if (n < 0) return std::nullopt;
  out.resize(static_cast<std::size_t>(n));
  return out;
}

// Everything `reader` makes of `bytes`, one result per frame boundary.
std::vector<ReadResult> read_all(FrameReader& reader, const Bytes& bytes) {
  std::vector<ReadResult> results;
  for (std::uint8_t b : bytes)
    if (const ReadResult r = reader.push(b); r != ReadResult::none) results.push_back(r);
  return results;
}

Bytes command_payload(float a, float alpha) {
  Bytes p(Command::size);
  Command{a, alpha}.write(p.data());
  return p;
}

}  // namespace

TEST(SerialProtocol, CrcMatchesTheStandardCheckValue) {
  const std::uint8_t digits[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(crc16(digits, 9), 0x29B1);  // CRC-16/CCITT-FALSE
  EXPECT_EQ(crc16(digits, 0), 0xFFFF);
}

TEST(SerialProtocol, CobsMatchesHandEncodedVectors) {
  EXPECT_EQ(cobs({}), (Bytes{0x01}));
  EXPECT_EQ(cobs({0x00}), (Bytes{0x01, 0x01}));
  EXPECT_EQ(cobs({0x00, 0x00}), (Bytes{0x01, 0x01, 0x01}));
  EXPECT_EQ(cobs({0x11, 0x22, 0x00, 0x33}), (Bytes{0x03, 0x11, 0x22, 0x02, 0x33}));
  EXPECT_EQ(cobs({0x11, 0x00, 0x00, 0x00}), (Bytes{0x02, 0x11, 0x01, 0x01, 0x01}));
  EXPECT_EQ(uncobs({0x03, 0x11, 0x22, 0x02, 0x33}), (Bytes{0x11, 0x22, 0x00, 0x33}));
  EXPECT_EQ(uncobs({0x01, 0x01, 0x01}), (Bytes{0x00, 0x00}));
}

TEST(SerialProtocol, CobsRoundTripsAndNeverEmitsZero) {
  std::mt19937_64 random(7);
  for (int trial = 0; trial < 2000; ++trial) {
    Bytes data(random() % (max_frame + 1));
    for (std::uint8_t& b : data) b = random() % 4 == 0 ? 0 : static_cast<std::uint8_t>(random());
    const Bytes encoded = cobs(data);
    ASSERT_EQ(encoded.size(), data.size() + 1);
    for (std::uint8_t b : encoded) ASSERT_NE(b, 0);
    ASSERT_EQ(uncobs(encoded), data);
  }
}

TEST(SerialProtocol, CobsRefusesWhatIsNotCobs) {
  EXPECT_EQ(uncobs({0x05, 0x11, 0x22}), std::nullopt);           // a block past the end
  EXPECT_EQ(uncobs({0x02, 0x11, 0x00, 0x22}), std::nullopt);     // a zero inside
  EXPECT_EQ(uncobs({0x04, 0x11, 0x22, 0x33}, 2), std::nullopt);  // longer than the room
  EXPECT_EQ(uncobs({0x02, 0x11, 0x02, 0x22}, 2), std::nullopt);  // the implied zero does not fit
}

TEST(SerialProtocol, ACommandFrameIsByteExact) {
  // 1.0f = 00 00 80 3F, -0.5f = 00 00 00 BF; CRC over the 12 bytes = 0x81C3.
  const Bytes raw{0x01, 0x01, 0x07, 0x08, 0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x00, 0xBF, 0xC3, 0x81};
  EXPECT_EQ(raw_frame(0x01, 7, command_payload(1.0f, -0.5f)), raw);
  EXPECT_EQ(on_wire(Command{1.0f, -0.5f}, 7), (Bytes{0x00, 0x05, 0x01, 0x01, 0x07, 0x08, 0x01, 0x03, 0x80, 0x3F, 0x01,
                                                     0x01, 0x04, 0xBF, 0xC3, 0x81, 0x00}));
}

TEST(SerialProtocol, EveryPayloadRoundTripsThroughTheReader) {
  FrameReader robot(Receiver::robot), host(Receiver::host);
  const auto read = [](FrameReader& reader, const Bytes& bytes) {
    EXPECT_EQ(read_all(reader, bytes), std::vector<ReadResult>{ReadResult::frame});
    return reader.frame();
  };

  Frame f = read(robot, on_wire(Command{0.25f, -3.5f}, 42));
  EXPECT_EQ(f.type, 0x01);
  EXPECT_EQ(f.seq, 42);
  const Command c = Command::read(f.payload);
  EXPECT_EQ(c.linear_acceleration, 0.25f);
  EXPECT_EQ(c.angular_acceleration, -3.5f);

  EXPECT_EQ(read(robot, on_wire(Enable{})).type, 0x02);
  EXPECT_EQ(read(robot, on_wire(Stop{})).type, 0x03);

  const Limits l = Limits::read(read(robot, on_wire(Limits{0.15f, 0.5f, 0.4f, 4.0f, 1.0f, 8.0f})).payload);
  EXPECT_EQ(l.wheel_base, 0.15f);
  EXPECT_EQ(l.max_wheel_speed, 0.5f);
  EXPECT_EQ(l.max_linear_speed, 0.4f);
  EXPECT_EQ(l.max_angular_speed, 4.0f);
  EXPECT_EQ(l.max_linear_acceleration, 1.0f);
  EXPECT_EQ(l.max_angular_acceleration, 8.0f);

  const Pose p = Pose::read(read(robot, on_wire(Pose{1.5f, -2.0f, 3.0f})).payload);
  EXPECT_EQ(p.x, 1.5f);
  EXPECT_EQ(p.y, -2.0f);
  EXPECT_EQ(p.theta, 3.0f);

  const Odometry o =
      Odometry::read(read(host, on_wire(Odometry{123456789u, 1, 2, 3, 0.25f, -0.5f, 0.125f, 0.375f})).payload);
  EXPECT_EQ(o.time_ms, 123456789u);
  EXPECT_EQ(o.x, 1);
  EXPECT_EQ(o.y, 2);
  EXPECT_EQ(o.theta, 3);
  EXPECT_EQ(o.v, 0.25f);
  EXPECT_EQ(o.w, -0.5f);
  EXPECT_EQ(o.left_speed, 0.125f);
  EXPECT_EQ(o.right_speed, 0.375f);

  const Status s = Status::read(
      read(host, on_wire(Status{4000000000u, status_enabled | status_saturated, 9, 7400, 1, 2, 3, 4, 5, 6, 65535}))
          .payload);
  EXPECT_EQ(s.time_ms, 4000000000u);
  EXPECT_EQ(s.flags, status_enabled | status_saturated);
  EXPECT_EQ(s.ack_seq, 9);
  EXPECT_EQ(s.battery_mv, 7400);
  EXPECT_EQ(s.frames_ok, 1);
  EXPECT_EQ(s.crc_errors, 2);
  EXPECT_EQ(s.length_errors, 3);
  EXPECT_EQ(s.type_errors, 4);
  EXPECT_EQ(s.version_errors, 5);
  EXPECT_EQ(s.value_errors, 6);
  EXPECT_EQ(s.watchdog_trips, 65535);
}

TEST(SerialProtocol, TheReaderRejectsEveryKindOfBadFrame) {
  FrameReader reader(Receiver::robot);
  const Bytes good = raw_frame(0x01, 1, command_payload(1, 0));
  const auto verdict = [&](const Bytes& bytes) {
    const std::vector<ReadResult> r = read_all(reader, bytes);
    return r.size() == 1 ? r[0] : ReadResult::none;
  };
  EXPECT_EQ(verdict(wrapped(good)), ReadResult::frame);

  Bytes flipped = good;
  flipped[6] ^= 0x01;
  EXPECT_EQ(verdict(wrapped(flipped)), ReadResult::crc_error);

  Bytes lying = good;
  lying[3] = 9;  // says 9 payload bytes, carries 8
  EXPECT_EQ(verdict(wrapped(resealed(lying))), ReadResult::length_error);
  EXPECT_EQ(verdict(wrapped(raw_frame(0x01, 1, Bytes(7, 1)))), ReadResult::length_error);  // 7 is not a command
  EXPECT_EQ(verdict(wrapped(Bytes{0x01, 0x01, 0x00})), ReadResult::length_error);          // shorter than a header
  EXPECT_EQ(verdict(Bytes(100, 0x55) + Bytes{0}), ReadResult::length_error);                // longer than any frame

  EXPECT_EQ(verdict(wrapped(raw_frame(0x7E, 1, command_payload(1, 0)))), ReadResult::type_error);
  EXPECT_EQ(verdict(wrapped(raw_frame(0x81, 1, Bytes(Odometry::size, 1)))), ReadResult::type_error);  // not for a robot

  Bytes future = good;
  future[0] = 2;
  EXPECT_EQ(verdict(wrapped(resealed(future))), ReadResult::version_error);
  EXPECT_EQ(reader.frame().version, 2);

  EXPECT_EQ(verdict(wrapped(good)), ReadResult::frame);  // and the reader is still fine
}

TEST(SerialProtocol, TheFrameAfterAnyGarbageIsReadWhole) {
  // Garbage of every length and content, zeros included, then one valid frame: the frame always
  // comes out, and garbage alone never passes for a frame.
  std::mt19937_64 random(2024);
  FrameReader reader(Receiver::host);
  for (int trial = 0; trial < 3000; ++trial) {
    Bytes garbage(random() % 300);
    for (std::uint8_t& b : garbage) b = static_cast<std::uint8_t>(random());
    const Odometry sent{static_cast<std::uint32_t>(trial), 0, 0, static_cast<float>(trial), 0, 0, 0, 0};
    const std::vector<ReadResult> results = read_all(reader, garbage + on_wire(sent));
    ASSERT_FALSE(results.empty());
    ASSERT_EQ(results.back(), ReadResult::frame) << "trial " << trial;
    ASSERT_EQ(std::count(results.begin(), results.end(), ReadResult::frame), 1) << "trial " << trial;
    ASSERT_EQ(Odometry::read(reader.frame().payload).time_ms, static_cast<std::uint32_t>(trial));
  }
}
