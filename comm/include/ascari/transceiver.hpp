// Typed inter-agent communication: Sender<T>, Receiver<T> and Transceiver<T> exchange any
// cereal-serializable type (structs, STL containers, nested) on a named topic, whether a
// simulator is there or not.
//
//   struct Pose { double x, y; template <class A> void serialize(A& a) { a(x, y); } };
//
//   void init(ascari::AgentSetup& agent) override {
//     poses_ = std::make_unique<ascari::Transceiver<Pose>>(agent, "pose");
//   }
//   void control(ascari::ControlStep& step) override {
//     for (const ascari::Message<Pose>& m : poses_->receive()) { ... m.sender, m.data, m.distance() ... }
//     poses_->receive([&](const ascari::Message<Pose>& m) { ... });   // the same one by one, each valid in the call
//     poses_->send(Pose{step.state(x_), step.state(y_)});          // broadcast
//     poses_->send_to("leader", Pose{...});                         // 1-to-1
//     poses_->send_to({"a", "b"}, Pose{...});                       // 1-to-N
//   }
//
// Delivery (docs/communication.md): a message sent during control step k is readable at
// control step k+1 at the earliest, later if a channel delays it; from one sender to one
// receiver messages keep their order unless a channel reorders them.
#pragma once

#include <ascari/control_law.hpp>
#include <ascari/detail/byte_archive.hpp>
#include <ascari/message_port.hpp>

#include <cereal/types/array.hpp>
#include <cereal/types/map.hpp>
#include <cereal/types/optional.hpp>
#include <cereal/types/string.hpp>
#include <cereal/types/utility.hpp>
#include <cereal/types/vector.hpp>

#include <concepts>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace ascari {

// A message as a receiver gets it. As a Reception it also tells what a radio would about the
// link (docs/communication.md, "What the receiver learns"), NaN when unknown: m.dx, m.dy (the
// sender's position less the receiver's, world frame), m.distance(), m.bearing(),
// m.relative_bearing() (from the receiver's heading), m.receiver_heading, m.rssi (dBm, from a
// `radio` stage). Positions are those of the step after the sending step.
template <class T>
struct Message : Reception {
  std::string sender;
  std::uint32_t sender_id = 0;  // the sender's index among the world's agents (0 .. N-1)
  double sent_at = 0;
  double delivered_at = 0;
  T data;
};

namespace detail {

template <class T>
constexpr std::string_view type_name() {
  // "constexpr std::string_view ascari::detail::type_name() [with T = Pose; ...]"
  constexpr std::string_view f = __PRETTY_FUNCTION__;
  constexpr std::size_t start = f.find("T = ") + 4;
  constexpr std::size_t end = f.find_first_of(";]", start);
  return f.substr(start, end - start);
}

constexpr std::uint64_t fnv1a(std::string_view s) {
  std::uint64_t h = 1469598103934665603ull;
  for (char c : s) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  return h;
}

template <class T>
TypeTag type_tag() {
  constexpr std::string_view name = type_name<T>();
  return {fnv1a(name), std::string(name)};
}

template <class T>
constexpr void check_serializable() {
  static_assert(cereal::traits::is_output_serializable<T, ByteOutputArchive>::value &&
                    cereal::traits::is_input_serializable<T, ByteInputArchive>::value,
                "ascari::Sender<T>/Receiver<T>: T must be serializable by cereal: give it a "
                "`template <class Archive> void serialize(Archive& a) { a(field1, field2, ...); }` member, "
                "and include the cereal/types/<container>.hpp header of every container it holds");
}

}  // namespace detail

template <class T>
class Sender {
public:
  Sender(Communicator& owner, std::string topic) : port_(&owner.messages()), topic_(std::move(topic)) {
    detail::check_serializable<T>();
    id_ = port_->open_topic(topic_, detail::type_tag<T>());
  }

  // To every agent the channel lets hear this one.
  void send(const T& message) { send_to(std::span<const std::string>(), message); }
  void send_to(const std::string& agent, const T& message) { send_to(std::span<const std::string>(&agent, 1), message); }
  void send_to(const std::vector<std::string>& agents, const T& message) { send_to(std::span<const std::string>(agents), message); }
  void send_to(std::span<const std::string> agents, const T& message) {
    // An archive as fresh for each message: its tables must not span messages.
    detail::ByteOutputArchive& archive = detail::next_archive(detail::this_threads_archive<detail::ByteOutputArchive>());
    archive(message);
    port_->send(id_, agents, archive.written());
  }
  const std::string& topic() const { return topic_; }

private:
  // What send() reads first, together: with thousands of agents each line is a cache miss.
  MessagePort* port_;
  std::uint32_t id_ = 0;
  std::string topic_;
};

template <class T>
class Receiver {
public:
  Receiver(Communicator& owner, std::string topic) : port_(&owner.messages()), topic_(std::move(topic)) {
    detail::check_serializable<T>();
    id_ = port_->open_topic(topic_, detail::type_tag<T>());
    // Room for a few messages now, next to the rest of the agent in memory, rather than at the
    // first message, wherever the heap has room then: with thousands of agents the step runs
    // faster when each agent's objects are together.
    received_.reserve(4);
  }

  // The messages delivered since the last call, oldest first. The vector is the receiver's
  // own, reused (with the buffers of its messages) at the next call.
  const std::vector<Message<T>>& receive() {
    const std::span<const IncomingMessage> incoming = port_->take(id_);
    if (incoming.empty()) {
      // The last messages are set aside as they are, not destroyed: with thousands of agents
      // each is a cache miss, and most steps bring an agent no mail.
      if (!received_.empty()) received_.swap(set_aside_);
      return received_;
    }
    if (received_.empty() && !set_aside_.empty()) received_.swap(set_aside_);
    received_.resize(incoming.size());
    auto& archive = detail::this_threads_archive<detail::ByteInputArchive>();
    for (std::size_t i = 0; i < incoming.size(); ++i) decode(incoming[i], received_[i], archive);
    return received_;
  }

  // The same messages, each handed to on_message(const Message<T>&) in turn and valid only
  // during that call: they are decoded one after the other into one message on the stack,
  // which stays in the cache, where the vector above is the receiver's own memory, a cache
  // miss per message in a world of thousands of agents. For a law that keeps what it needs
  // from a message rather than the message itself.
  template <class OnMessage>
    requires std::invocable<OnMessage&, const Message<T>&>
  void receive(OnMessage&& on_message) {
    const std::span<const IncomingMessage> incoming = port_->take(id_);
    if (incoming.empty()) return;
    Message<T> m;
    auto& archive = detail::this_threads_archive<detail::ByteInputArchive>();
    for (const IncomingMessage& in : incoming) {
      decode(in, m, archive);
      on_message(std::as_const(m));
    }
  }
  const std::string& topic() const { return topic_; }

private:
  void decode(const IncomingMessage& in, Message<T>& m, std::optional<detail::ByteInputArchive>& kept) const {
    m.sender.assign(in.sender_name);
    m.sender_id = in.sender;
    m.sent_at = in.sent_at;
    m.delivered_at = in.delivered_at;
    static_cast<Reception&>(m) = in.reception;
    detail::ByteInputArchive& archive = detail::next_archive(kept, in.bytes);  // as fresh, like the sender's
    try {
      archive(m.data);
    } catch (const cereal::Exception& e) {
      // Same type name, different layout: a peer built from other sources.
      throw std::runtime_error("topic '" + topic_ + "': the message from '" + m.sender + "' does not decode as " +
                               std::string(detail::type_name<T>()) + ": " + e.what());
    }
  }

  // What receive() reads at every step, together: with thousands of agents each line is a
  // cache miss.
  MessagePort* port_;
  std::uint32_t id_ = 0;
  std::vector<Message<T>> received_;
  std::vector<Message<T>> set_aside_;  // received_'s last messages while it is empty; one of the two always is
  std::string topic_;
};

// A sender and a receiver on the same topic: what an agent usually wants.
template <class T>
class Transceiver : public Sender<T>, public Receiver<T> {
public:
  Transceiver(Communicator& owner, std::string topic) : Sender<T>(owner, topic), Receiver<T>(owner, topic) {}
  using Sender<T>::topic;
};

}  // namespace ascari
