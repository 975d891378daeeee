// Agents whose control laws run outside the engine (agent processes): the engine hands them
// the states of a control step and takes their commands back before integrating.
#pragma once

#include "state_database.hpp"

namespace ascari {

class RemoteAgents {
public:
  virtual ~RemoteAgents() = default;
  // False when no agent runs elsewhere: the engine then only polls.
  virtual bool active() const = 0;
  virtual void send_states(const StateDatabase& database) = 0;
  virtual void receive_commands(StateDatabase& database) = 0;
  // Serve the network between control steps without blocking.
  virtual void poll() = 0;
};

}  // namespace ascari
