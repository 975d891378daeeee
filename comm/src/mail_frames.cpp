#include "mail_frames.hpp"

#include <stdexcept>

namespace ascari {

void to_frame(const IncomingMessage& message, const TopicDirectory& topics, wire::Delivery& out) {
  out.sender = message.sender;
  out.topic = topics.name(message.topic);
  out.type_hash = message.type_hash;
  out.type_name = topics.type_name(message.type_hash);
  out.sent_at = message.sent_at;
  out.delivered_at = message.delivered_at;
  out.dx = message.reception.dx;
  out.dy = message.reception.dy;
  out.receiver_heading = message.reception.receiver_heading;
  out.rssi = message.reception.rssi;
  out.bytes.assign(message.bytes.begin(), message.bytes.end());
}

void from_frame(wire::Delivery&& delivery, TopicDirectory& topics, const AgentDirectory& agents, InboxFiller& inbox) {
  if (delivery.sender >= agents.size())
    throw wire::ProtocolError("a message from sender " + std::to_string(delivery.sender) + ", the world has " + std::to_string(agents.size()));
  topics.add_type({delivery.type_hash, delivery.type_name});
  auto message = std::make_shared<SharedMessage>();
  message->sender = delivery.sender;
  message->topic = topics.intern(delivery.topic);
  message->type_hash = delivery.type_hash;
  message->sent_at = delivery.sent_at;
  message->bytes = std::move(delivery.bytes);
  inbox.add(std::move(message), delivery.delivered_at, agents,
            {delivery.dx, delivery.dy, delivery.receiver_heading, delivery.rssi});
}

void to_frame(const OutgoingMessage& message, const TopicDirectory& topics, wire::Outgoing& out) {
  out.topic = topics.name(message.topic);
  out.type_hash = message.type_hash;
  out.type_name = topics.type_name(message.type_hash);
  out.broadcast = message.broadcast;
  out.to = message.to;
  out.bytes.assign(message.bytes.begin(), message.bytes.end());
}

void from_frame(wire::Outgoing& message, TopicDirectory& topics, OutgoingMessage& out) {
  topics.add_type({message.type_hash, message.type_name});
  out.topic = topics.intern(message.topic);
  out.type_hash = message.type_hash;
  out.broadcast = message.broadcast;
  out.to.swap(message.to);
  out.bytes.swap(message.bytes);
}

void from_frame(wire::DirectMessage& message, TopicDirectory& topics, const AgentDirectory& agents, OutgoingMessage& out) {
  out.to.clear();
  for (const std::string& name : message.to) {
    const std::uint32_t* id = agents.find(name);
    if (!id) throw std::invalid_argument("no agent '" + name + "' to send to");
    out.to.push_back(*id);
  }
  topics.add_type({message.type_hash, message.type_name});
  out.topic = topics.intern(message.topic);
  out.type_hash = message.type_hash;
  out.broadcast = message.broadcast;
  out.bytes.swap(message.bytes);
}

void to_frame(const IncomingMessage& message, std::uint32_t receiver, const TopicDirectory& topics, const AgentDirectory& agents,
              wire::DirectMessage& out) {
  out.sender = message.sender_name;
  out.topic = topics.name(message.topic);
  out.type_hash = message.type_hash;
  out.type_name = topics.type_name(message.type_hash);
  out.broadcast = false;
  out.to.resize(1);
  out.to[0] = agents.name(receiver);
  out.sent_at = message.sent_at;
  out.bytes.assign(message.bytes.begin(), message.bytes.end());
}

}  // namespace ascari
