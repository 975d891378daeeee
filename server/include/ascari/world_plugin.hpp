// The world-plugin API: scenario objects the simulator owns — tasks with positions, deadlines
// and states, a traffic graph — updated from the agents' true states and their messages, and
// published to the agents through the same transceivers they use between themselves, and to
// viewers as drawings. The paper's "the tasks' state is sent through the network by the
// simulator, so the various agents can know if a task is already taken, or expired".
//
//   class Tasks : public ascari::WorldPlugin {
//   public:
//     static ascari::PluginDescription describe() { return {"tasks", "1.0", "Tasks that appear and expire", {...}}; }
//     void init(ascari::WorldSetup& world) override {
//       board_ = std::make_unique<ascari::Sender<Board>>(world, "tasks");       // to every agent
//       claims_ = std::make_unique<ascari::Receiver<Claim>>(world, "claims");   // every agent's claims
//     }
//     void update(ascari::WorldStep& step) override { ... board_->send(board); }
//   };
//   ASCARI_PLUGIN(Tasks)
//
// Configured in WORLD, in the order they run:
//
//   WORLD_PLUGINS:
//   - plugin: tasks
//     count: 10
//
// Timing, like an agent's: update() runs at every control step, before the control laws,
// with the states of that step; it receives every message the agents sent, on the topics it
// opened, at the control step before (whatever the channel did with them: the simulator sees
// all); what it sends is readable by the agents at the next control step, to all of them or
// to those named, without passing through the channel chain. Its messages come from a sender
// named "world/PLUGIN" (Message<T>::sender_id N + k for the k-th world plugin, N agents).
#pragma once

#include <ascari/filter_module.hpp>
#include <ascari/message_port.hpp>
#include <ascari/plugin.hpp>
#include <ascari/publisher.hpp>
#include <ascari/value.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace ascari {

// What a world plugin learns once, in init(). Its drawings and metrics (ascari/publisher.hpp):
// metrics appear in --stats as `metrics.PLUGIN.NAME`.
class WorldSetup : public Communicator, public Publisher {
public:
  virtual ~WorldSetup() = default;
  // "world/PLUGIN": the sender name its messages carry.
  virtual const std::string& name() const = 0;
  // Its entry in WORLD_PLUGINS: every key but `plugin`.
  virtual const Parameters& parameters() const = 0;
  // The world variables (every WORLD key that is not one of the simulator's).
  virtual const Parameters& world() const = 0;
  // Every agent of the world, in the config's order: AgentStates::agents has them in that order.
  virtual const std::vector<std::string>& agents() const = 0;
  virtual double control_period() const = 0;
  // A seed of its own, derived from the world SEED, for its random draws.
  virtual std::uint64_t seed() const = 0;
};

// Derive from this, give the class a static describe() (see plugin.hpp), export it with
// ASCARI_PLUGIN(Class). Exceptions from any verb stop the run with a message naming the
// plugin and the step.
class WorldPlugin {
public:
  using PluginBase = WorldPlugin;
  static constexpr PluginKind plugin_kind = PluginKind::world;

  virtual ~WorldPlugin() = default;
  virtual void init(WorldSetup& /*world*/) {}
  // At every control step, before the control laws: the true states of every agent.
  virtual void update(const AgentStates& /*states*/) {}
  virtual void reset() {}
  virtual void destroy() {}
};

}  // namespace ascari
