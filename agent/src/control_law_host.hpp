// Runs one agent's control law: gives it its setup, calls it at each control step, and turns
// whatever goes wrong inside it (an exception, a non-finite command) into a ControlLawError
// naming the agent and the step. The same host serves agents in the server and in their own
// process.
#pragma once

#include "plugin_loader.hpp"
#include "world.hpp"

#include <ascari/control_law.hpp>

#include <limits>
#include <span>
#include <stdexcept>
#include <string>

namespace ascari {

class ControlLawError : public std::runtime_error {
public:
  ControlLawError(const std::string& agent, std::uint64_t step, const std::string& message)
      : std::runtime_error("agent '" + agent + "', step " + std::to_string(step) + ": " + message), agent_(agent), step_(step) {}
  const std::string& agent() const { return agent_; }
  std::uint64_t step() const { return step_; }

private:
  std::string agent_;
  std::uint64_t step_;
};

class ControlLawHost final : public AgentSetup {
public:
  // Loads the agent's CONTROLLER (throws ConfigError at its place in the config when it
  // cannot). The law's transceivers use `port`.
  ControlLawHost(const WorldConfig& world, const AgentConfig& agent, PluginLoader& plugins, MessagePort& port);

  void init();
  // At a control step: runs the law unless it asked to idle (ControlStep::idle_until) past
  // `time` and no message was delivered to the agent for this step (`mail`).
  void control(double time, std::uint64_t step, std::span<const double> state, std::span<double> command, bool mail) {
    if (runs(time, idle_until_, mail)) idle_until_ = control(*law_, time, step, state, command);
  }
  // Whether a law that asked to idle until `idle_until` runs at a control step at `time`.
  static bool runs(double time, double idle_until, bool mail) { return mail || !(time < idle_until); }
  // Runs the law at hand, whatever it asked, and returns until when it asked to idle: for a
  // pass over thousands of agents, which keeps their laws' addresses and idle times side by
  // side. The host's own object is then read only when something goes wrong (with 10,000
  // agents each object a step reads is a cache miss).
  double control(ControlLaw& law, double time, std::uint64_t step, std::span<const double> state, std::span<double> command);
  void reset();
  void destroy();

  ControlLaw& law() const { return *law_; }
  // For such a pass: asks for the first lines of the law object, where a law keeps what it
  // reads at every step (see docs/writing-a-control-law.md), some agents ahead.
  static void prefetch(const ControlLaw& law) {
    const char* first = reinterpret_cast<const char*>(&law);
    for (std::size_t line = 0; line < law_lines_prefetched; ++line) __builtin_prefetch(first + 64 * line);
  }
  static constexpr std::size_t law_lines_prefetched = 3;

  // AgentSetup
  const std::string& name() const override { return agent_->name; }
  const std::string& behavior() const override { return behavior_->name; }
  const std::vector<std::string>& state_names() const override { return behavior_->states; }
  const std::vector<std::string>& command_names() const override { return behavior_->commands; }
  const Parameters& parameters() const override { return agent_->parameters; }
  const Parameters& world() const override { return world_->world; }
  const std::vector<std::string>& agents() const override { return world_->agent_names; }
  const std::vector<Obstacle>& obstacles() const override { return world_->obstacles; }
  double control_period() const override { return world_->control_period(); }
  std::uint64_t seed() const override { return agent_->seed; }
  MessagePort& messages() override { return *port_; }

private:
  template <class Call>
  void guarded(std::uint64_t step, const char* phase, Call&& call);

  const WorldConfig* world_;
  const AgentConfig* agent_;
  const BehaviorConfig* behavior_;
  MessagePort* port_;
  PluginObject<ControlLaw> law_;
  double idle_until_ = -std::numeric_limits<double>::infinity();
  bool destroyed_ = false;
};

}  // namespace ascari
