// Mail between an agent process and the server, and between a real agent and the server: the
// mailbox's messages as frame payloads carry them (topic and type by name, since topic numbers
// are local to a process; agents by id in frames, by name in datagrams) and back.
#pragma once

#include "mailbox.hpp"
#include "wire_format.hpp"

namespace ascari {

void to_frame(const IncomingMessage& message, const TopicDirectory& topics, wire::Delivery& out);
// Adds the delivery to an agent's next inbox.
void from_frame(wire::Delivery&& delivery, TopicDirectory& topics, const AgentDirectory& agents, InboxFiller& inbox);

void to_frame(const OutgoingMessage& message, const TopicDirectory& topics, wire::Outgoing& out);
void from_frame(wire::Outgoing& message, TopicDirectory& topics, OutgoingMessage& out);

// A real agent's message datagram as an outbox entry; throws std::invalid_argument, before
// anything is interned, when a receiver is not an agent of the world.
void from_frame(wire::DirectMessage& message, TopicDirectory& topics, const AgentDirectory& agents, OutgoingMessage& out);
// One delivery to `receiver` as the datagram that carries it: addressed to that agent only.
// The datagram has no reception fields: a real agent reads NaN for the offset, distance, bearing and RSSI.
void to_frame(const IncomingMessage& message, std::uint32_t receiver, const TopicDirectory& topics, const AgentDirectory& agents,
              wire::DirectMessage& out);

}  // namespace ascari
