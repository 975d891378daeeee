// The wire format: header layout byte by byte, payload round trips, and every way a frame
// can be wrong, each refused with a ProtocolError that says why.
#include "frame_codec.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace ascari::wire;

namespace {
std::span<const std::uint8_t, header_size> header_of(std::span<const std::uint8_t> frame) {
  return std::span<const std::uint8_t, header_size>(frame.data(), header_size);
}
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ProtocolError& e) {
    return e.what();
  }
  return "(no error)";
}
}  // namespace

TEST(Wire, HeaderLayoutIsFixedLittleEndian) {
  FrameEncoder encoder;
  const auto frame = encoder.encode(FrameType::step_state, 0x01020304, 0x1122334455667788ull, Refusal{"x"});
  const std::vector<std::uint8_t> head(frame.begin(), frame.begin() + header_size);
  const std::vector<std::uint8_t> expected = {'A', 'S', 'C', '1', 2, 0, 4, 0, 4, 3, 2, 1,
                                              static_cast<std::uint8_t>(frame.size() - header_size), 0, 0, 0,
                                              0x88, 0x77, 0x66, 0x55, 0x44, 0x33, 0x22, 0x11};
  EXPECT_EQ(head, expected);
  const FrameHeader h = decode_header(header_of(frame), default_max_payload);
  EXPECT_EQ(h.type, FrameType::step_state);
  EXPECT_EQ(h.sender, 0x01020304u);
  EXPECT_EQ(h.step, 0x1122334455667788ull);
  EXPECT_EQ(h.payload_size, frame.size() - header_size);
}

TEST(Wire, PayloadsRoundTrip) {
  FrameEncoder encoder;
  const StepState out{1.25, {{3, {1.0, -2.5, 1e300}}, {7, {}}}};
  const auto frame = encoder.encode(FrameType::step_state, 0, 9, out);
  StepState in;
  decode_payload(frame.subspan(header_size), in);
  ASSERT_EQ(in.agents.size(), 2u);
  EXPECT_EQ(in.time, 1.25);
  EXPECT_EQ(in.agents[0].agent, 3u);
  EXPECT_EQ(in.agents[0].state, (std::vector<double>{1.0, -2.5, 1e300}));
  EXPECT_TRUE(in.agents[1].state.empty());

  const Hello hello{"agent", 1, {"a", "b_1"}, "0123456789abcdef", "secret"};
  Hello back;
  decode_payload(encoder.encode(FrameType::hello, 0, 0, hello).subspan(header_size), back);
  EXPECT_EQ(back.agents, hello.agents);
  EXPECT_EQ(back.token, "secret");
  EXPECT_EQ(back.config_digest, hello.config_digest);
}

// A delivery carries what the receiver learns of the link: four f64 after delivered_at, NaN
// when unknown (as by default).
TEST(Wire, DeliveriesCarryTheReception) {
  FrameEncoder encoder;
  Delivery known{3, "ping", 42, "Ping", 0.5, 0.51, 3.0, -4.0, 0.25, -58.5, {9, 8, 7}};
  Delivery unknown;  // the defaults
  unknown.sender = 1;
  const StepState out{0.51, {{2, {1.0}, {known, unknown}}}};
  StepState in;
  decode_payload(encoder.encode(FrameType::step_state, 0, 51, out).subspan(header_size), in);
  ASSERT_EQ(in.agents.size(), 1u);
  ASSERT_EQ(in.agents[0].inbox.size(), 2u);
  const Delivery& a = in.agents[0].inbox[0];
  EXPECT_EQ(a.sender, 3u);
  EXPECT_EQ(a.topic, "ping");
  EXPECT_EQ(a.delivered_at, 0.51);
  EXPECT_EQ(a.dx, 3.0);
  EXPECT_EQ(a.dy, -4.0);
  EXPECT_EQ(a.receiver_heading, 0.25);
  EXPECT_EQ(a.rssi, -58.5);
  EXPECT_EQ(a.bytes, known.bytes);
  const Delivery& b = in.agents[0].inbox[1];
  EXPECT_TRUE(std::isnan(b.dx) && std::isnan(b.dy) && std::isnan(b.receiver_heading) && std::isnan(b.rssi));
  EXPECT_TRUE(b.bytes.empty());
  // The layout: the four values follow delivered_at, before the message's bytes.
  const auto with = encoder.encode(FrameType::step_state, 0, 0, StepState{0, {{0, {}, {known}}}});
  const std::size_t with_size = with.size();
  known.bytes.clear();
  const std::size_t without_bytes = encoder.encode(FrameType::step_state, 0, 0, StepState{0, {{0, {}, {known}}}}).size();
  EXPECT_EQ(with_size - without_bytes, 3u);
  // header, endianness byte, time, one agent: id, no state, one delivery: sender, topic, type
  // hash, type name, sent_at, delivered_at, dx, dy, heading, rssi, no bytes.
  EXPECT_EQ(without_bytes, header_size + 1 + 8 + 8 + 4 + 8 + 8 + 4 + (8 + 4) + 8 + (8 + 4) + 8 * 2 + 8 * 4 + 8);
}

TEST(Wire, RealAgentDatagramsRoundTrip) {
  FrameEncoder encoder;
  const StateReport report{"r1", 12.5, {0.25, -1.0, 3.0}};
  StateReport report_back;
  decode_payload(encoder.encode(FrameType::state_report, 0, 0, report).subspan(header_size), report_back);
  EXPECT_EQ(report_back.agent, "r1");
  EXPECT_EQ(report_back.time, 12.5);
  EXPECT_EQ(report_back.state, report.state);

  const DirectMessage message{"r1", "beacon", 42, "Beacon", false, {"r2", "s_3"}, 1.5, {1, 2, 3}};
  DirectMessage message_back;
  const auto frame = encoder.encode(FrameType::message, 0, 0, message);
  EXPECT_EQ(decode_header(header_of(frame), default_max_payload).type, FrameType::message);
  decode_payload(frame.subspan(header_size), message_back);
  EXPECT_EQ(message_back.sender, "r1");
  EXPECT_EQ(message_back.to, message.to);
  EXPECT_FALSE(message_back.broadcast);
  EXPECT_EQ(message_back.type_hash, 42u);
  EXPECT_EQ(message_back.bytes, message.bytes);
}

TEST(Wire, EncodingReusesItsBuffer) {
  FrameEncoder encoder;
  const StepCommands c{{{0, {1, 2}, {}, {}}, {1, {3, 4}, {}, {}}}};
  const std::uint8_t* first = encoder.encode(FrameType::step_commands, 0, 1, c).data();
  for (int k = 0; k < 100; ++k) EXPECT_EQ(encoder.encode(FrameType::step_commands, 0, k, c).data(), first);
}

TEST(Wire, RefusesBytesThatAreNotTheProtocol) {
  std::array<std::uint8_t, header_size> junk{};
  const std::string http = "GET / HTTP/1.1\r\nHost: x\r\n\r\n";
  std::copy_n(http.begin(), header_size, junk.begin());
  EXPECT_EQ(error_of([&] { decode_header(junk, default_max_payload); }), "not the ASCARI protocol (bad magic bytes)");
}

TEST(Wire, RefusesAnotherVersionAnUnknownTypeAndOversizeFrames) {
  FrameEncoder encoder;
  const auto frame = encoder.encode(FrameType::hello, 0, 0, Refusal{"r"});
  std::array<std::uint8_t, header_size> h;
  std::copy_n(frame.begin(), header_size, h.begin());
  auto versioned = h;
  versioned[4] = 1;
  EXPECT_EQ(error_of([&] { decode_header(versioned, default_max_payload); }), "protocol version 1, this side speaks version 2");
  auto typed = h;
  typed[6] = 99;
  EXPECT_EQ(error_of([&] { decode_header(typed, default_max_payload); }), "unknown frame type 99");
  auto big = h;
  big[12] = 0, big[13] = 0, big[14] = 0, big[15] = 0x10;  // 256 MiB
  EXPECT_EQ(error_of([&] { decode_header(big, default_max_payload); }), "frame of 268435456 bytes is over the limit of 16777216");
}

TEST(Wire, RefusesTruncatedTrailingAndForgedPayloads) {
  FrameEncoder encoder;
  const auto frame = encoder.encode(FrameType::step_state, 0, 0, StepState{2.0, {{1, {1, 2, 3}}}});
  const std::vector<std::uint8_t> payload(frame.begin() + header_size, frame.end());
  StepState s;
  const std::vector<std::uint8_t> truncated(payload.begin(), payload.end() - 3);
  EXPECT_NE(error_of([&] { decode_payload(truncated, s); }).find("payload does not decode"), std::string::npos);
  std::vector<std::uint8_t> trailing = payload;
  trailing.push_back(0);
  EXPECT_EQ(error_of([&] { decode_payload(trailing, s); }), "payload has 1 bytes left over");
  // A list length of 2^60 elements must be refused before anything is allocated.
  std::vector<std::uint8_t> forged = payload;
  const std::size_t length_at = 1 + 8;  // endianness byte, time
  for (int k = 0; k < 8; ++k) forged[length_at + k] = k == 7 ? 0x10 : 0;
  EXPECT_NE(error_of([&] { decode_payload(forged, s); }).find("does not fit in the"), std::string::npos);
  EXPECT_NE(error_of([&] { decode_payload(std::vector<std::uint8_t>{}, s); }).find("payload does not decode"), std::string::npos);
}

TEST(Wire, ADatagramHoldsExactlyOneFrame) {
  FrameEncoder encoder;
  const auto frame = encoder.encode(FrameType::state_report, 0, 0, StateReport{"r1", 1, {1, 2, 3}});
  const std::vector<std::uint8_t> whole(frame.begin(), frame.end());
  EXPECT_EQ(decode_datagram(whole).type, FrameType::state_report);
  EXPECT_EQ(error_of([&] { decode_datagram(std::vector<std::uint8_t>(whole.begin(), whole.begin() + 10)); }),
            "a datagram of 10 bytes, shorter than the 24-byte frame header");
  const std::size_t payload = whole.size() - header_size;
  EXPECT_EQ(error_of([&] { decode_datagram(std::vector<std::uint8_t>(whole.begin(), whole.end() - 1)); }),
            "truncated: the header announces " + std::to_string(payload) + " payload bytes, the datagram carries " +
                std::to_string(payload - 1));
  std::vector<std::uint8_t> trailing = whole;
  trailing.push_back(0);
  EXPECT_EQ(error_of([&] { decode_datagram(trailing); }), "bytes after the frame: the header announces " + std::to_string(payload) +
                                                              " payload bytes, the datagram carries " + std::to_string(payload + 1));
  std::vector<std::uint8_t> big = whole;
  big.resize(max_datagram_size + 1);
  EXPECT_EQ(error_of([&] { decode_datagram(big); }), "a datagram of 65508 bytes, over the limit of 65507");
  std::vector<std::uint8_t> announced = whole;
  announced[14] = 1;  // a payload size of 64 KiB and more
  EXPECT_NE(error_of([&] { decode_datagram(announced); }).find("is over the limit of 65483"), std::string::npos);
}
