#include "mail_frames.hpp"

namespace ascari {

void to_frame(const SharedMessage& message, double delivered_at, const TopicDirectory& topics, wire::Delivery& out) {
  out.sender = message.sender;
  out.topic = topics.name(message.topic);
  out.type_hash = message.type_hash;
  out.type_name = topics.type_name(message.type_hash);
  out.sent_at = message.sent_at;
  out.delivered_at = delivered_at;
  out.bytes.assign(message.bytes.begin(), message.bytes.end());
}

InboxEntry from_frame(wire::Delivery&& delivery, TopicDirectory& topics) {
  topics.add_type({delivery.type_hash, delivery.type_name});
  auto message = std::make_shared<SharedMessage>();
  message->sender = delivery.sender;
  message->topic = topics.intern(delivery.topic);
  message->type_hash = delivery.type_hash;
  message->sent_at = delivery.sent_at;
  message->bytes = std::move(delivery.bytes);
  return {std::move(message), delivery.delivered_at};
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

}  // namespace ascari
