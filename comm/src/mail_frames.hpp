// Mail between an agent process and the server: the mailbox's messages as frame payloads
// carry them (topic and type by name, since topic numbers are local to a process) and back.
#pragma once

#include "mailbox.hpp"
#include "wire_format.hpp"

namespace ascari {

void to_frame(const IncomingMessage& message, const TopicDirectory& topics, wire::Delivery& out);
// Adds the delivery to an agent's next inbox.
void from_frame(wire::Delivery&& delivery, TopicDirectory& topics, const AgentDirectory& agents, InboxFiller& inbox);

void to_frame(const OutgoingMessage& message, const TopicDirectory& topics, wire::Outgoing& out);
void from_frame(wire::Outgoing& message, TopicDirectory& topics, OutgoingMessage& out);

}  // namespace ascari
