// The control-law interface: the only code a user must write. A control law reads its
// sensors (its state, by name), the time and its parameters, and sets its actuators (the
// control commands of its behaviour). Nothing of the simulator shows here, so the same plugin
// binary runs inside the server, in its own agent process, and on a real robot.
#pragma once

#include <ascari/message_port.hpp>
#include <ascari/obstacle.hpp>
#include <ascari/plugin.hpp>
#include <ascari/publisher.hpp>
#include <ascari/value.hpp>

#include <cstdint>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace ascari {

struct StateId {
  std::size_t index;
};
struct CommandId {
  std::size_t index;
};

namespace detail {
inline std::size_t index_of(const std::vector<std::string>& names, std::string_view name, const char* what,
                            const std::string& agent) {
  for (std::size_t k = 0; k < names.size(); ++k)
    if (names[k] == name) return k;
  std::string known;
  for (const std::string& n : names) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("agent '" + agent + "' has no " + what + " '" + std::string(name) + "' (it has: " + known + ")");
}
}  // namespace detail

// What a control law learns once, in init(): who it is and how it is configured.
// Drawings and metrics: see ascari/publisher.hpp.
class AgentSetup : public Communicator, public Publisher {
public:
  virtual ~AgentSetup() = default;
  virtual const std::string& name() const = 0;
  virtual const std::string& behavior() const = 0;
  virtual const std::vector<std::string>& state_names() const = 0;
  virtual const std::vector<std::string>& command_names() const = 0;
  // The agent's own entry in the config: every key that is not one of the simulator's.
  virtual const Parameters& parameters() const = 0;
  // The world variables (every WORLD key that is not one of the simulator's).
  virtual const Parameters& world() const = 0;
  // Every agent of the world, this one included, in the config's order (real ones too).
  virtual const std::vector<std::string>& agents() const = 0;
  // The world's static obstacles (OBSTACLES): a read-only map, the same everywhere the law runs.
  virtual const std::vector<Obstacle>& obstacles() const = 0;
  // Seconds between two calls of control().
  virtual double control_period() const = 0;
  // A seed of this agent's own, derived from the world SEED, for the law's random draws.
  virtual std::uint64_t seed() const = 0;

  // Resolve names once here, then use the ids in control() for speed.
  StateId state(std::string_view name) const { return {detail::index_of(state_names(), name, "state", this->name())}; }
  CommandId command(std::string_view name) const {
    return {detail::index_of(command_names(), name, "control command", this->name())};
  }
};

// What a control law sees at each control step: time, sensors, actuators. Valid during the
// call to control() it is handed to: keep the values, not the step.
class ControlStep {
public:
  ControlStep(const AgentSetup& agent) : agent_(&agent) {}

  double time() const { return time_; }
  std::uint64_t step() const { return step_; }
  const AgentSetup& agent() const { return *agent_; }

  double state(StateId id) const { return state_[id.index]; }
  double state(std::string_view name) const { return state_[agent_->state(name).index]; }
  std::span<const double> states() const { return state_; }

  // Commands hold their value until set again; they start at zero.
  void command(CommandId id, double value) { command_[id.index] = value; }
  void command(std::string_view name, double value) { command_[agent_->command(name).index] = value; }
  double command(CommandId id) const { return command_[id.index]; }
  std::span<const double> commands() const { return command_; }

  // The law has nothing to do before simulated time `time` unless a message comes: control()
  // is not called at the control steps before then at which no message is delivered to this
  // agent (commands keep their values). Asked anew at every call: without it, control() runs
  // at the next control step.
  void idle_until(double time) { idle_until_ = time; }

  // For the host that runs the law.
  void bind(double time, std::uint64_t step, std::span<const double> state, std::span<double> command) {
    time_ = time;
    step_ = step;
    state_ = state;
    command_ = command;
  }
  double idle_until() const { return idle_until_; }

private:
  const AgentSetup* agent_;
  double time_ = 0.0;
  std::uint64_t step_ = 0;
  std::span<const double> state_;
  std::span<double> command_;
  double idle_until_ = -std::numeric_limits<double>::infinity();
};

// Derive from this, give the class a static describe() (see plugin.hpp), export it with
// ASCARI_PLUGIN(Class). All four verbs have harmless defaults; allocate in init().
class ControlLaw {
public:
  using PluginBase = ControlLaw;
  static constexpr PluginKind plugin_kind = PluginKind::control_law;

  virtual ~ControlLaw() = default;
  // Once, before the first step: read parameters, resolve state and command names.
  virtual void init(AgentSetup& /*agent*/) {}
  // At every control step (every CONTROL_PERIOD seconds of simulated time), unless it asked
  // to idle (ControlStep::idle_until).
  virtual void control(ControlStep& /*step*/) {}
  // When the simulation is reset to its initial state.
  virtual void reset() {}
  // Once, after the last step, before the object is deleted.
  virtual void destroy() {}
};

}  // namespace ascari
