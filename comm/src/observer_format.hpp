// The observer protocol (docs/protocol.md, "Observers"): what ascari-server publishes to the
// viewers attached to it. Its own frames, apart from the agent wire format: a fixed 20-byte
// little-endian header, then a cereal portable-binary payload whose strings and lists are
// bounded by the bytes left in the frame (wire::text, wire::list), so that a forged length is
// refused before anything is allocated.
#pragma once

#include "frame_codec.hpp"

#include <ascari/drawing.hpp>
#include <ascari/obstacle.hpp>

#include <cereal/archives/portable_binary.hpp>
#include <cereal/types/common.hpp>  // the enums

#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace ascari::observer {

using wire::ProtocolError;

inline constexpr std::uint32_t magic = 0x314F5341;  // "ASO1" on the wire
inline constexpr std::uint16_t protocol_version = 3;  // 2: snapshots say who can hear whom; 3: events carry distance and RSSI
inline constexpr std::size_t header_size = 20;
inline constexpr std::uint32_t max_hello_payload = 4096;            // what an observer may send
inline constexpr std::uint32_t max_published_payload = 256u << 20;  // what a viewer accepts

enum class FrameType : std::uint16_t {
  hello = 1,     // observer -> server: who I am
  world = 2,     // server -> observer, once: the world being simulated
  refusal = 3,   // server -> observer: not accepted, with the reason; the connection then closes
  snapshot = 4,  // server -> observer: the latest states, status and message events
  drawings = 5,  // server -> observer: every layer the control laws publish, when one changed
  end = 6,       // server -> observer: the run is over
};
const char* frame_type_name(FrameType type);

struct FrameHeader {
  FrameType type = FrameType::hello;
  std::uint32_t payload_size = 0;
  std::uint64_t step = 0;
};

// Layout: magic u32 | version u16 | type u16 | payload size u32 | step u64.
void encode_header(const FrameHeader& header, std::span<std::uint8_t, header_size> out);
// Checks magic, version, type and size against max_payload; throws ProtocolError naming the fault.
FrameHeader decode_header(std::span<const std::uint8_t, header_size> in, std::uint32_t max_payload);

// ---- payloads ----------------------------------------------------------------------------

struct Hello {
  std::string client;  // e.g. "ascari-viewer 0.1.0", for the server's log
  std::string token;   // the server's --token, when it has one
  template <class Archive> void serialize(Archive& a) {
    wire::text(a, client);
    wire::text(a, token);
  }
};

struct Refusal {
  std::string reason;
  template <class Archive> void serialize(Archive& a) { wire::text(a, reason); }
};

// A parameter or world variable as the config has it, for display.
struct Setting {
  std::string key;
  std::string text;
  template <class Archive> void serialize(Archive& a) {
    wire::text(a, key);
    wire::text(a, text);
  }
};

struct Behavior {
  std::string name;
  std::vector<std::string> states;
  std::vector<std::string> commands;
  template <class Archive> void serialize(Archive& a) {
    wire::text(a, name);
    wire::list(a, states);
    wire::list(a, commands);
  }
};

struct Agent {
  std::string name;
  std::uint32_t behavior = 0;
  double radius = 0;  // COMMUNICATION_AREA; infinite when not given
  std::string controller;
  bool process = false;  // its control law runs in an ascari-agent process
  std::vector<Setting> parameters;
  template <class Archive> void serialize(Archive& a) {
    wire::text(a, name);
    a(behavior, radius);
    wire::text(a, controller);
    a(process);
    wire::list(a, parameters);
  }
};

struct Stage {
  std::string plugin;
  std::vector<Setting> parameters;
  template <class Archive> void serialize(Archive& a) {
    wire::text(a, plugin);
    wire::list(a, parameters);
  }
};

using ascari::Obstacle;  // the world's OBSTACLES (ascari/obstacle.hpp)

struct World {
  std::string config;  // the config file as the server was given it
  double time_step = 0;
  double control_period = 0;
  double duration = 0;          // 0: until stopped
  std::vector<double> bounds;   // empty, or xmin, ymin, xmax, ymax (the BOUNDS world variable)
  std::vector<Behavior> behaviors;
  std::vector<Agent> agents;
  std::vector<Stage> channel;   // the COMMUNICATION chain whose filter snapshots show (WorldConfig::linked_chain())
  std::vector<Stage> world_plugins;  // WORLD_PLUGINS: drawing layers of agent index N + k are the k-th's
  std::vector<Obstacle> obstacles;
  template <class Archive> void serialize(Archive& a) {
    wire::text(a, config);
    a(time_step, control_period, duration);
    wire::list(a, bounds);
    wire::list(a, behaviors);
    wire::list(a, agents);
    wire::list(a, channel);
    wire::list(a, world_plugins);
    wire::list(a, obstacles);
  }

  // Where agent i's state and command start in a snapshot's flat vectors, and their sums.
  std::vector<std::size_t> state_offsets() const;
  std::vector<std::size_t> command_offsets() const;
  // Throws ProtocolError when the description contradicts itself (a behaviour out of range, bounds of the wrong size).
  void validate() const;
};

// What happened to a message since the last snapshot (see MessageEvent in the server).
struct Event {
  enum class Kind : std::uint8_t { sent = 0, delivered = 1, dropped = 2 };
  Kind kind = Kind::sent;
  std::uint32_t sender = 0;
  std::uint32_t receiver = 0;  // the sender for `sent`
  std::uint32_t topic = 0;     // index into Snapshot::names
  std::int32_t stage = -1;     // dropped: the stage of the chain that dropped it
  std::uint32_t reason = 0;    // dropped: index into Snapshot::names
  // delivered and dropped: between sender and receiver in the states the channel routed the
  // message by (m), and the RSSI a stage set (dBm); NaN when unknown, as in a trace.
  double distance = std::numeric_limits<double>::quiet_NaN();
  double rssi = std::numeric_limits<double>::quiet_NaN();
  template <class Archive> void serialize(Archive& a) { a(kind, sender, receiver, topic, stage, reason, distance, rssi); }
};

// Whom one sender could reach when it last sent (within the last second of simulated time),
// as the channel stages' updateFilter() left it; a sender that reaches everyone is not listed.
struct Hearing {
  std::uint32_t sender = 0;
  std::vector<std::uint32_t> receivers;  // ascending
  template <class Archive> void serialize(Archive& a) {
    a(sender);
    wire::list(a, receivers);
  }
};

struct Snapshot {
  double time = 0;
  double rtf = 0;    // measured over the last second of wall time
  double speed = 0;  // the real-time factor asked for; 0: as fast as possible
  bool paused = false;
  std::uint32_t observers = 0;
  std::vector<double> states;    // every agent's state, in agent order (World::state_offsets)
  std::vector<double> commands;  // likewise
  std::vector<std::uint32_t> frozen;  // agents whose process was lost (ON_AGENT_FAILURE: freeze)
  std::vector<std::string> names;     // topics and drop reasons the events refer to
  std::vector<Event> events;
  std::uint64_t events_omitted = 0;  // over the per-snapshot limit, counted only
  // Who can hear whom, from the server's filter table; false when nobody knows (a replay, a
  // world without channel stages): a viewer may then work it out from the areas.
  bool hearing_known = false;
  std::vector<Hearing> hearing;
  template <class Archive> void serialize(Archive& a) {
    a(time, rtf, speed, paused, observers);
    wire::list(a, states);
    wire::list(a, commands);
    wire::list(a, frozen);
    wire::list(a, names);
    wire::list(a, events);
    a(events_omitted, hearing_known);
    wire::list(a, hearing);
  }
  // Throws ProtocolError unless the vectors fit `world` and every index is in range.
  void validate(const World& world) const;
};

struct Layer {
  std::uint32_t agent = 0;  // who publishes it: an agent, or N + k for the k-th world plugin
  std::string name;
  std::vector<Shape> shapes;
  template <class Archive> void serialize(Archive& a) {
    a(agent);
    wire::text(a, name);
    wire::list(a, shapes);
  }
};

struct DrawingSet {
  std::vector<Layer> layers;
  template <class Archive> void serialize(Archive& a) { wire::list(a, layers); }
  void validate(const World& world) const;
};

struct End {
  std::string reason;  // "finished", "interrupted", or the error that ended the run
  bool failed = false;
  template <class Archive> void serialize(Archive& a) {
    wire::text(a, reason);
    a(failed);
  }
};

// ---- frames ------------------------------------------------------------------------------

// A whole frame, header and payload, ready to write.
template <class Payload>
std::vector<std::uint8_t> encode(FrameType type, std::uint64_t step, const Payload& payload);

// Whatever an observer connection delivers, cut into frames.
class FrameSplitter {
public:
  explicit FrameSplitter(std::uint32_t max_payload) : max_payload_(max_payload) {}
  void append(std::span<const std::uint8_t> bytes);
  struct Frame {
    FrameHeader header;
    std::span<const std::uint8_t> payload;  // valid until the next append()
  };
  // The next whole frame, if there is one; throws ProtocolError for a bad header, as soon
  // as its bytes are in.
  std::optional<Frame> next();
  // Bytes held of a frame not yet whole.
  std::size_t pending() const { return bytes_.size() - begin_; }

private:
  std::uint32_t max_payload_;
  std::vector<std::uint8_t> bytes_;
  std::size_t begin_ = 0;
};

}  // namespace ascari::observer

template <class Payload>
std::vector<std::uint8_t> ascari::observer::encode(FrameType type, std::uint64_t step, const Payload& payload) {
  std::vector<std::uint8_t> frame(header_size);
  {
    ascari::detail::ByteSink sink(frame);
    std::ostream stream(&sink);
    cereal::PortableBinaryOutputArchive archive(stream);
    archive(payload);
  }
  encode_header({type, static_cast<std::uint32_t>(frame.size() - header_size), step},
                std::span<std::uint8_t, header_size>(frame.data(), header_size));
  return frame;
}
