// The wire format between ascari-server and its agent processes (docs/protocol.md): a fixed
// 24-byte little-endian header, then a cereal portable-binary payload of the frame's type.
#pragma once

#include <ascari/detail/byte_stream.hpp>
#include <ascari/drawing.hpp>
#include <ascari/obstacle.hpp>

#include <cereal/cereal.hpp>

#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <streambuf>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace ascari::wire {

inline constexpr std::uint32_t magic = 0x31435341;  // "ASC1" on the wire
inline constexpr std::uint16_t protocol_version = 2;  // 2: step commands carry what the laws published
inline constexpr std::size_t header_size = 24;
inline constexpr std::uint32_t default_max_payload = 16u << 20;
// Real agents send one frame per UDP datagram: the largest UDP payload over IPv4.
inline constexpr std::size_t max_datagram_size = 65507;

enum class FrameType : std::uint16_t {
  hello = 1,          // peer -> server: who I am
  welcome = 2,        // server -> peer: accepted
  refusal = 3,        // either way: not accepted, with the reason; the connection then closes
  step_state = 4,     // server -> agent process: states of its agents for one control step
  step_commands = 5,  // agent process -> server: their commands for that step
  agent_failure = 6,  // agent process -> server: a control law failed
  shutdown = 7,       // server -> peer: the run is over
  // Real agents (SIMULATED: 0), one frame per UDP datagram, no handshake:
  state_report = 8,   // a real agent or a localisation system -> server: an agent's measured state
  message = 9,        // real agent -> real agent, real agent <-> server: one message
};
const char* frame_type_name(FrameType type);

struct FrameHeader {
  std::uint16_t version = protocol_version;
  FrameType type = FrameType::hello;
  std::uint32_t sender = 0;  // agent id of the first agent a process hosts; 0 for the server
  std::uint64_t step = 0;
  std::uint32_t payload_size = 0;
};

// A peer that does not speak the protocol, or speaks it wrong.
class ProtocolError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

void encode_header(const FrameHeader& header, std::span<std::uint8_t, header_size> out);
// Checks magic, version and size against max_payload; throws ProtocolError naming the fault.
FrameHeader decode_header(std::span<const std::uint8_t, header_size> in, std::uint32_t max_payload);

// ---- bounded containers ------------------------------------------------------------------
// Payloads serialise their strings and lists through these instead of cereal's own, so that a
// length field is checked against the bytes actually left in the frame before anything is
// allocated: a forged length can never make the decoder reserve gigabytes.

namespace detail {
// The payload being decoded on this thread.
const ascari::detail::ByteSource*& current_source();
// Throws ProtocolError unless `count` elements of at least `min_bytes_each` fit in what is left.
void check_length(std::uint64_t count, std::size_t min_bytes_each);
}  // namespace detail

template <class Archive>
void text(Archive& a, std::string& s) {
  if constexpr (Archive::is_saving::value) {
    a(cereal::make_size_tag(static_cast<cereal::size_type>(s.size())));
    a(cereal::binary_data(s.data(), s.size()));
  } else {
    cereal::size_type n = 0;
    a(cereal::make_size_tag(n));
    detail::check_length(n, 1);
    s.resize(static_cast<std::size_t>(n));
    a(cereal::binary_data(s.data(), s.size()));
  }
}

template <class Archive, class T>
void list(Archive& a, std::vector<T>& v) {
  if constexpr (Archive::is_saving::value) {
    a(cereal::make_size_tag(static_cast<cereal::size_type>(v.size())));
  } else {
    cereal::size_type n = 0;
    a(cereal::make_size_tag(n));
    // Every element takes at least its own size on the wire (numbers) or a size tag (the rest).
    detail::check_length(n, std::is_arithmetic_v<T> ? sizeof(T) : sizeof(cereal::size_type));
    v.resize(static_cast<std::size_t>(n));
  }
  for (T& item : v) {
    if constexpr (std::is_same_v<T, std::string>) text(a, item);
    else a(item);
  }
}

// ---- payloads ----------------------------------------------------------------------------

struct Hello {
  std::string role = "agent";
  std::uint32_t plugin_abi = 0;
  std::vector<std::string> agents;  // the agents this process hosts
  std::string config_digest;        // of the config file's bytes: both sides must run the same world
  std::string token;
  template <class Archive> void serialize(Archive& a) {
    text(a, role);
    a(plugin_abi);
    list(a, agents);
    text(a, config_digest);
    text(a, token);
  }
};

struct Welcome {
  std::vector<std::uint32_t> agent_ids;  // aligned with Hello::agents
  std::uint64_t seed = 0;                // the server's SEED (it may come from --seed)
  template <class Archive> void serialize(Archive& a) {
    list(a, agent_ids);
    a(seed);
  }
};

struct Refusal {
  std::string reason;
  template <class Archive> void serialize(Archive& a) { text(a, reason); }
};

// A message an agent sent during a control step.
struct Outgoing {
  std::string topic;
  std::uint64_t type_hash = 0;
  std::string type_name;
  bool broadcast = true;
  std::vector<std::uint32_t> to;  // agent ids, when not a broadcast
  std::vector<std::uint8_t> bytes;
  template <class Archive> void serialize(Archive& a) {
    text(a, topic);
    a(type_hash);
    text(a, type_name);
    a(broadcast);
    list(a, to);
    list(a, bytes);
  }
};

// A message handed to an agent at a control step, with what the receiver learns of the link
// (ascari::Reception: NaN when unknown).
struct Delivery {
  std::uint32_t sender = 0;
  std::string topic;
  std::uint64_t type_hash = 0;
  std::string type_name;
  double sent_at = 0;
  double delivered_at = 0;
  double dx = std::numeric_limits<double>::quiet_NaN();  // m, world frame: sender less receiver
  double dy = std::numeric_limits<double>::quiet_NaN();
  double receiver_heading = std::numeric_limits<double>::quiet_NaN();  // rad
  double rssi = std::numeric_limits<double>::quiet_NaN();              // dBm
  std::vector<std::uint8_t> bytes;
  template <class Archive> void serialize(Archive& a) {
    a(sender);
    text(a, topic);
    a(type_hash);
    text(a, type_name);
    a(sent_at, delivered_at);
    a(dx, dy, receiver_heading, rssi);
    list(a, bytes);
  }
};

struct AgentState {
  std::uint32_t agent = 0;
  std::vector<double> state;
  std::vector<Delivery> inbox;
  template <class Archive> void serialize(Archive& a) {
    a(agent);
    list(a, state);
    list(a, inbox);
  }
};

struct StepState {
  double time = 0;
  std::vector<AgentState> agents;
  template <class Archive> void serialize(Archive& a) {
    a(time);
    list(a, agents);
  }
};

// What a control law published since its last step commands (see PublicationTracker): the drawing
// layers that changed, whole; the metric values that changed; the series samples added.
struct DrawingLayer {
  std::string name;
  std::vector<Shape> shapes;
  template <class Archive> void serialize(Archive& a) {
    text(a, name);
    list(a, shapes);
  }
};
struct MetricValue {
  std::string name;
  double value = 0;
  template <class Archive> void serialize(Archive& a) {
    text(a, name);
    a(value);
  }
};
struct MetricSample {
  double time = 0, value = 0;
  template <class Archive> void serialize(Archive& a) { a(time, value); }
};
struct MetricSamples {
  std::string name;
  std::vector<MetricSample> samples;
  template <class Archive> void serialize(Archive& a) {
    text(a, name);
    list(a, samples);
  }
};
struct Publication {
  std::vector<DrawingLayer> layers;
  std::vector<MetricValue> values;
  std::vector<MetricSamples> series;
  template <class Archive> void serialize(Archive& a) {
    list(a, layers);
    list(a, values);
    list(a, series);
  }
  bool empty() const { return layers.empty() && values.empty() && series.empty(); }
  void clear() {
    layers.clear();
    values.clear();
    series.clear();
  }
};

struct AgentCommand {
  std::uint32_t agent = 0;
  std::vector<double> command;
  std::vector<Outgoing> outbox;
  Publication published;
  template <class Archive> void serialize(Archive& a) {
    a(agent);
    list(a, command);
    list(a, outbox);
    a(published);
  }
};

struct StepCommands {
  std::vector<AgentCommand> agents;
  template <class Archive> void serialize(Archive& a) { list(a, agents); }
};

struct AgentFailure {
  std::string message;  // "agent 'NAME', step K: ..."
  template <class Archive> void serialize(Archive& a) { text(a, message); }
};

struct Shutdown {
  std::string reason;
  bool failed = false;  // the run ended with an error (the reason)
  template <class Archive> void serialize(Archive& a) {
    text(a, reason);
    a(failed);
  }
};

// The measured state of a real agent, in its behaviour's state order. `time` is the reporter's
// clock (seconds, any origin): a report older than the last one taken from the same agent is
// ignored (datagrams may arrive out of order).
struct StateReport {
  std::string agent;
  double time = 0;
  std::vector<double> state;
  template <class Archive> void serialize(Archive& a) {
    text(a, agent);
    a(time);
    list(a, state);
  }
};

// A message between real agents directly, or between a real agent and the server (which
// routes it to or from simulated agents). Agents by name: the datagram stands alone.
struct DirectMessage {
  std::string sender;
  std::string topic;
  std::uint64_t type_hash = 0;
  std::string type_name;
  bool broadcast = true;
  std::vector<std::string> to;  // when not a broadcast
  double sent_at = 0;           // the sender's control time
  std::vector<std::uint8_t> bytes;
  template <class Archive> void serialize(Archive& a) {
    text(a, sender);
    text(a, topic);
    a(type_hash);
    text(a, type_name);
    a(broadcast);
    list(a, to);
    a(sent_at);
    list(a, bytes);
  }
};

}  // namespace ascari::wire

namespace ascari {
// The drawing types on the wire (found by cereal through argument-dependent lookup).
template <class Archive> void serialize(Archive& a, Point& p) { a(p.x, p.y); }
template <class Archive> void serialize(Archive& a, Color& c) { a(c.r, c.g, c.b, c.a); }
template <class Archive> void serialize(Archive& a, Shape& s) {
  a(s.kind);
  wire::list(a, s.points);
  a(s.color, s.size, s.radius, s.filled);
  wire::text(a, s.text);
}
template <class Archive> void serialize(Archive& a, Obstacle& o) {
  wire::list(a, o.points);
  a(o.closed);
}
}  // namespace ascari
