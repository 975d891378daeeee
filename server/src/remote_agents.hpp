// Agents whose control laws run outside the engine (agent processes): the engine hands them
// the states of a control step and takes their commands back before integrating.
#pragma once

#include "mailbox.hpp"
#include "publication.hpp"
#include "state_database.hpp"

#include <functional>
#include <string>
#include <vector>

namespace ascari {

// Where the network side's log lines go (ascari-server prints them on standard error).
using LogSink = std::function<void(const std::string&)>;

class RemoteAgents {
public:
  virtual ~RemoteAgents() = default;
  // False when no agent runs elsewhere: the engine then only polls.
  virtual bool active() const = 0;
  // The states of a control step and, for each remote agent, its mailbox's inbox (topics
  // numbered in `topics`).
  virtual void send_states(const StateDatabase& database, std::vector<Mailbox>& mailboxes, const TopicDirectory& topics) = 0;
  // Their commands, and what they sent into their mailboxes' outboxes.
  virtual void receive_commands(StateDatabase& database, std::vector<Mailbox>& mailboxes, TopicDirectory& topics) = 0;
  // What agent i's control law published (drawings, metrics), as its last commands brought
  // it; null when it published nothing or does not run elsewhere.
  virtual const Publisher* published(std::size_t agent) const = 0;
  // Serve the network between control steps without blocking.
  virtual void poll() = 0;
};

}  // namespace ascari
