// The agent's end of the communication facility, as the host provides it. Transceivers are
// built on it; a control law never uses it directly. The same interface is served inside the
// server (agents as threads), in an agent process, and on a real robot (direct links), which
// is why a control law's communication code does not change between them.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace ascari {

// What a message's type is called on the wire: a stable hash of its name, and the name for
// error messages. Two agents must use the same C++ type for the same topic.
struct TypeTag {
  std::uint64_t hash = 0;
  std::string name;
};

// What the receiver learns of the link with a message, as a real radio tells it (ARGoS's
// range-and-bearing sensor, Webots' receiver): measured from the true states the channel saw
// when it routed the message — those after the sending step's integration, see
// docs/communication.md — and NaN when unknown. The offset is stored and the angles computed
// when asked, so that a law that does not read them does not pay for them.
struct Reception {
  static constexpr double unknown = std::numeric_limits<double>::quiet_NaN();
  double dx = unknown, dy = unknown;  // m, world frame: the sender's x, y less the receiver's; NaN unless both have them
  double receiver_heading = unknown;  // rad: the receiver's theta state then; NaN without one
  double rssi = unknown;              // dBm: the received signal strength a channel stage (radio) computed

  // m, from the receiver to the sender.
  double distance() const { return std::sqrt(dx * dx + dy * dy); }
  // rad in [-pi, pi]: the direction in which the receiver sees the sender, world frame (0: +x, pi/2: +y).
  double bearing() const { return std::atan2(dy, dx); }
  // rad in [-pi, pi]: the same from the receiver's heading (0: straight ahead, > 0: to its left).
  double relative_bearing() const { return std::remainder(bearing() - receiver_heading, 2 * std::numbers::pi); }
};

struct IncomingMessage {
  std::uint32_t sender = 0;      // the sender's agent id
  std::uint32_t topic = 0;       // the topic's number in this process (see open_topic)
  std::string_view sender_name;
  double sent_at = 0;            // simulated time of the control step it was sent in
  double delivered_at = 0;       // simulated time it became readable here
  std::span<const std::uint8_t> bytes;  // the serialized message
  std::uint64_t type_hash = 0;   // TypeTag::hash of the sender's type
  Reception reception;           // per receiver: this receiver's link with the sender
};

class MessagePort {
public:
  virtual ~MessagePort() = default;
  // Declares that this agent uses `topic` with messages of `type`; returns the topic's id
  // for send() and take(). Throws std::invalid_argument if this agent already uses the
  // topic with another type.
  virtual std::uint32_t open_topic(std::string_view topic, const TypeTag& type) = 0;
  // Sends serialized bytes on a topic: to every agent the channel lets hear it when `to` is
  // empty, else to the agents named. Throws std::invalid_argument for an unknown name.
  virtual void send(std::uint32_t topic, std::span<const std::string> to, std::span<const std::uint8_t> bytes) = 0;
  // Messages on the topic delivered since the last call, oldest first; each is returned once.
  // The span and what it points to stay valid until the next take() of the topic or the next
  // step.
  // Throws std::runtime_error naming both types when a message of another type arrived.
  virtual std::span<const IncomingMessage> take(std::uint32_t topic) = 0;
};

// Whatever transceivers are made from: an agent's setup (AgentSetup), a world plugin's
// (WorldSetup).
class Communicator {
public:
  // Where its transceivers send and receive (see ascari/transceiver.hpp).
  virtual MessagePort& messages() = 0;

protected:
  ~Communicator() = default;
};

}  // namespace ascari
