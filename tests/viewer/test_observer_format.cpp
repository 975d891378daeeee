// The observer frames byte by byte, their payloads round trip, and every way a frame can be
// wrong is refused with a ProtocolError saying why, before anything is allocated; the control
// channel's command lines and the RunControl they drive.
#include "observer_control.hpp"
#include "observer_format.hpp"
#include "observer_world.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <thread>

using namespace ascari;
using namespace ascari::observer;

namespace {
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ProtocolError& e) {
    return e.what();
  }
  return "(no error)";
}

std::span<const std::uint8_t, header_size> head(const std::vector<std::uint8_t>& frame) {
  return std::span<const std::uint8_t, header_size>(frame.data(), header_size);
}

template <class Payload>
Payload round_trip(FrameType type, const Payload& out) {
  const std::vector<std::uint8_t> frame = encode(type, 7, out);
  EXPECT_EQ(decode_header(head(frame), max_published_payload).payload_size, frame.size() - header_size);
  Payload in;
  wire::decode_payload(std::span<const std::uint8_t>(frame).subspan(header_size), in);
  return in;
}

World small_world() {
  World w;
  w.config = "w.yaml";
  w.time_step = 0.01;
  w.bounds = {-1, -2, 3, 4};
  w.behaviors = {{"unicycle", {"x", "y", "theta"}, {"v", "w"}}, {"point", {"x", "y"}, {}}};
  w.agents = {{"a", 0, 10, "go_to_goal", true, {{"goal", "[1, 2]"}}}, {"b", 1, std::numeric_limits<double>::infinity(), "", false, {}}};
  w.channel = {{"range", {{"area", "both"}}}};
  return w;
}
}  // namespace

TEST(ObserverFormat, HeaderLayoutIsFixedLittleEndian) {
  const std::vector<std::uint8_t> frame = encode(FrameType::snapshot, 0x1122334455667788ull, End{"x", false});
  const std::vector<std::uint8_t> expected = {'A', 'S', 'O', '1', observer::protocol_version, 0, 4, 0, static_cast<std::uint8_t>(frame.size() - header_size), 0, 0, 0,
                                              0x88, 0x77, 0x66, 0x55, 0x44, 0x33, 0x22, 0x11};
  EXPECT_EQ(std::vector<std::uint8_t>(frame.begin(), frame.begin() + header_size), expected);
  const FrameHeader h = decode_header(head(frame), max_published_payload);
  EXPECT_EQ(h.type, FrameType::snapshot);
  EXPECT_EQ(h.step, 0x1122334455667788ull);
}

TEST(ObserverFormat, PayloadsRoundTrip) {
  const World w = round_trip(FrameType::world, small_world());
  EXPECT_EQ(w.agents.size(), 2u);
  EXPECT_EQ(w.agents[0].parameters[0].text, "[1, 2]");
  EXPECT_TRUE(std::isinf(w.agents[1].radius));
  EXPECT_EQ(w.bounds, (std::vector<double>{-1, -2, 3, 4}));
  EXPECT_EQ(w.state_offsets(), (std::vector<std::size_t>{0, 3, 5}));
  EXPECT_EQ(w.command_offsets(), (std::vector<std::size_t>{0, 2, 2}));

  Snapshot s;
  s.time = 1.5;
  s.rtf = 9.5;
  s.speed = 10;
  s.paused = true;
  s.states = {1, 2, 3, 4, 5};
  s.commands = {0.5, -0.5};
  s.names = {"beacon", "random loss"};
  s.events = {{Event::Kind::dropped, 0, 1, 0, 1, 1, 7.5, -81.25}};
  s.events_omitted = 3;
  s.hearing_known = true;
  s.hearing = {{1, {0}}};
  const Snapshot back = round_trip(FrameType::snapshot, s);
  EXPECT_EQ(back.states, s.states);
  EXPECT_TRUE(back.paused);
  ASSERT_EQ(back.events.size(), 1u);
  EXPECT_EQ(back.events[0].kind, Event::Kind::dropped);
  EXPECT_EQ(back.events[0].distance, 7.5);
  EXPECT_EQ(back.events[0].rssi, -81.25);
  EXPECT_EQ(back.events[0].stage, 1);
  EXPECT_EQ(back.events_omitted, 3u);
  EXPECT_TRUE(back.hearing_known);
  ASSERT_EQ(back.hearing.size(), 1u);
  EXPECT_EQ(back.hearing[0].receivers, std::vector<std::uint32_t>{0});
  EXPECT_NO_THROW(back.validate(w));

  Drawings d;
  d.layer("route").polyline({{0, 0}, {1, 1}}, Color{1, 2, 3, 4}, 2).circle({5, 5}, 2.5, {}, true).text({1, 2}, "hello");
  DrawingSet set{{{1, "route", d.layers().front().shapes()}}};
  const DrawingSet got = round_trip(FrameType::drawings, set);
  ASSERT_EQ(got.layers.size(), 1u);
  EXPECT_EQ(got.layers[0].shapes, d.layers().front().shapes());
  EXPECT_NO_THROW(got.validate(w));
}

TEST(ObserverFormat, BadHeadersAreRefusedWithTheReason) {
  std::vector<std::uint8_t> frame = encode(FrameType::hello, 0, Hello{"x", ""});
  frame[0] = 'X';
  EXPECT_EQ(error_of([&] { decode_header(head(frame), max_hello_payload); }), "not the ASCARI observer protocol (bad magic bytes)");
  frame[0] = 'A';
  frame[4] = 1;
  EXPECT_EQ(error_of([&] { decode_header(head(frame), max_hello_payload); }), "observer protocol version 1, this side speaks version " + std::to_string(observer::protocol_version));
  frame[4] = observer::protocol_version;
  frame[6] = 99;
  EXPECT_EQ(error_of([&] { decode_header(head(frame), max_hello_payload); }), "unknown observer frame type 99");
  frame[6] = 1;
  frame[10] = 1;  // 65536 + ...
  EXPECT_NE(error_of([&] { decode_header(head(frame), max_hello_payload); }).find("over the limit of 4096"), std::string::npos);
}

TEST(ObserverFormat, ForgedLengthsAreRefusedBeforeAllocating) {
  // A hello whose first string claims 2^60 bytes.
  std::vector<std::uint8_t> payload = {1};
  for (int k = 0; k < 8; ++k) payload.push_back(k == 7 ? 0x10 : 0);
  Hello h;
  EXPECT_NE(error_of([&] { wire::decode_payload(payload, h); }).find("does not fit in the 0 bytes left"), std::string::npos);
  // A snapshot whose state list claims more numbers than there are bytes.
  Snapshot s;
  s.states = {1, 2};
  std::vector<std::uint8_t> frame = encode(FrameType::snapshot, 0, s);
  const std::size_t states_length = header_size + 1 + 8 * 3 + 1 + 4;  // endianness, time, rtf, speed, paused, observers
  frame[states_length] = 200;
  Snapshot back;
  EXPECT_NE(error_of([&] { wire::decode_payload(std::span<const std::uint8_t>(frame).subspan(header_size), back); }).find("a length of 200"),
            std::string::npos);
  // Bytes left over.
  std::vector<std::uint8_t> longer = encode(FrameType::end, 0, End{"x", false});
  longer.push_back(0);
  End e;
  EXPECT_NE(error_of([&] { wire::decode_payload(std::span<const std::uint8_t>(longer).subspan(header_size), e); }).find("1 bytes left over"),
            std::string::npos);
}

TEST(ObserverFormat, FramesThatContradictTheWorldAreRefused) {
  const World w = small_world();
  Snapshot s;
  s.states = {1, 2, 3, 4};
  s.commands = {0, 0};
  EXPECT_NE(error_of([&] { s.validate(w); }).find("4 state values"), std::string::npos);
  s.states.push_back(5);
  s.events = {{static_cast<Event::Kind>(7), 0, 1, 0, -1, 0}};
  s.names = {"t"};
  EXPECT_NE(error_of([&] { s.validate(w); }).find("event kind 7"), std::string::npos);
  s.events = {{Event::Kind::sent, 0, 0, 3, -1, 0}};
  EXPECT_NE(error_of([&] { s.validate(w); }).find("name index"), std::string::npos);
  DrawingSet d{{{0, "l", {Shape{Shape::Kind::circle, {}, {}, 1, 1, false, {}}}}}};
  EXPECT_NE(error_of([&] { d.validate(w); }).find("a shape with 0 points"), std::string::npos);
  World bad = w;
  bad.bounds = {1, 2};
  EXPECT_NE(error_of([&] { bad.validate(); }).find("bounds of 2 numbers"), std::string::npos);
}

TEST(ObserverFormat, SplitterWaitsForWholeFrames) {
  FrameSplitter split(max_published_payload);
  const std::vector<std::uint8_t> a = encode(FrameType::end, 1, End{"finished", false});
  const std::vector<std::uint8_t> b = encode(FrameType::refusal, 2, Refusal{"no"});
  std::vector<std::uint8_t> both = a;
  both.insert(both.end(), b.begin(), b.end());
  split.append(std::span<const std::uint8_t>(both).first(5));
  EXPECT_FALSE(split.next());
  split.append(std::span<const std::uint8_t>(both).subspan(5, a.size()));
  const auto first = split.next();
  ASSERT_TRUE(first);
  EXPECT_EQ(first->header.step, 1u);
  EXPECT_FALSE(split.next());
  split.append(std::span<const std::uint8_t>(both).subspan(5 + a.size()));
  const auto second = split.next();
  ASSERT_TRUE(second);
  EXPECT_EQ(second->header.type, FrameType::refusal);
  EXPECT_EQ(split.pending(), 0u);
}

TEST(ObserverFormat, WorldDescriptionFromAConfig) {
  const WorldConfig config = parse_world(R"(
WORLD:
  BOUNDS: [-5, -5, 5, 'R']
  R: 5
  BEHAVIORS:
  - name: u
    states: [x, y]
    DYNAMIC_MAP: {x: '0', y: '0'}
  AGENTS:
  - agent: a
    BEHAVIOR: u
    COMMUNICATION_AREA: circle(3)
    INITIAL: {x: 0, y: 0}
    goal: ['2*R', 1]
)",
                                         "inline.yaml", ".");
  EXPECT_THROW(describe_world(config, {}), ConfigError);  // 'R' is defined below BOUNDS: a text
  const WorldConfig good = parse_world(R"(
WORLD:
  R: 5
  BOUNDS: [-5, -5, 5, 'R']
  BEHAVIORS:
  - name: u
    states: [x, y]
    DYNAMIC_MAP: {x: '0', y: '0'}
  AGENTS:
  - agent: a
    BEHAVIOR: u
    COMMUNICATION_AREA: circle(3)
    INITIAL: {x: 0, y: 0}
    goal: ['2*R', 1]
)",
                                       "inline.yaml", ".");
  const World w = describe_world(good, {true});
  EXPECT_EQ(w.bounds, (std::vector<double>{-5, -5, 5, 5}));
  ASSERT_EQ(w.agents.size(), 1u);
  EXPECT_EQ(w.agents[0].radius, 3);
  EXPECT_TRUE(w.agents[0].process);
  ASSERT_EQ(w.agents[0].parameters.size(), 1u);
  EXPECT_EQ(w.agents[0].parameters[0].text, "[2*R = 10, 1]");
}

TEST(ControlCommands, LinesDriveTheRunControl) {
  RunControl c(0, false);
  EXPECT_FALSE(c.holding());
  EXPECT_EQ(apply_control_command(c, "pause"), std::nullopt);
  EXPECT_TRUE(c.paused());
  EXPECT_FALSE(c.next_step(std::chrono::milliseconds(1)));
  EXPECT_EQ(apply_control_command(c, " step   3 "), std::nullopt);
  for (int k = 0; k < 3; ++k) {
    EXPECT_FALSE(c.paused());
    EXPECT_TRUE(c.next_step(std::chrono::milliseconds(1)));
    c.step_taken();
  }
  EXPECT_TRUE(c.paused());
  EXPECT_FALSE(c.next_step(std::chrono::milliseconds(1)));
  EXPECT_EQ(apply_control_command(c, "speed 2.5"), std::nullopt);
  EXPECT_EQ(c.speed(), 2.5);
  EXPECT_EQ(apply_control_command(c, "speed max"), std::nullopt);
  EXPECT_EQ(c.speed(), 0);
  EXPECT_EQ(apply_control_command(c, "resume"), std::nullopt);
  EXPECT_FALSE(c.holding());
  EXPECT_EQ(apply_control_command(c, "stop"), std::nullopt);
  EXPECT_TRUE(c.stop_requested());

  EXPECT_EQ(apply_control_command(c, "speed 0"), "speed: expected a positive number or 'max', got '0'");
  EXPECT_EQ(apply_control_command(c, "step -2"), "step: expected a whole number of steps > 0, got '-2'");
  EXPECT_EQ(apply_control_command(c, "jump"), "cannot do 'jump'; commands: status, pause, resume, step [N], speed X|max, stop");
  EXPECT_EQ(apply_control_command(c, "pause now"), "cannot do 'pause now'; commands: status, pause, resume, step [N], speed X|max, stop");
  EXPECT_EQ(speed_text(0), "max");
  EXPECT_EQ(speed_text(10), "10");
}

// A pause asked while a step is in flight is reported once the step is over.
TEST(ControlCommands, APauseDuringAStepIsReportedWhenTheStepEnds) {
  RunControl c(0, false);
  c.set_stepping(true);
  c.pause();
  EXPECT_TRUE(c.holding()) << "no further step starts";
  EXPECT_FALSE(c.paused()) << "the step in flight is still running";
  c.set_stepping(false);
  EXPECT_TRUE(c.paused());
}

TEST(ControlCommands, AResumeWakesAWaitingRun) {
  RunControl c(0, true);
  std::thread resumer([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    c.resume();
  });
  const auto start = std::chrono::steady_clock::now();
  EXPECT_TRUE(c.next_step(std::chrono::seconds(5)));
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(2));
  resumer.join();
}
