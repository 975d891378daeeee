#include "control_law_host.hpp"

#include <cmath>

namespace ascari {

ControlLawHost::ControlLawHost(const WorldConfig& world, const AgentConfig& agent, PluginLoader& plugins, MessagePort& port)
    : world_(&world), agent_(&agent), behavior_(&world.behaviors[agent.behavior]), port_(&port) {
  try {
    law_ = plugins.create<ControlLaw>(agent.controller);
  } catch (const PluginError& e) {
    throw ConfigError(agent.controller_where, "CONTROLLER of agent '" + agent.name + "': " + e.what());
  }
}

template <class Call>
void ControlLawHost::guarded(std::uint64_t step, const char* phase, Call&& call) {
  try {
    call();
  } catch (const std::exception& e) {
    throw ControlLawError(agent_->name, step, std::string("control law failed in ") + phase + ": " + e.what());
  } catch (...) {
    throw ControlLawError(agent_->name, step, std::string("control law failed in ") + phase + " with a non-standard exception");
  }
}

void ControlLawHost::init() {
  guarded(0, "init", [&] { law_->init(*this); });
}

double ControlLawHost::control(ControlLaw& law, double time, std::uint64_t step, std::span<const double> state,
                             std::span<double> command) {
  ControlStep now(*this);
  now.bind(time, step, state, command);
  guarded(step, "control", [&] { law.control(now); });
  for (std::size_t k = 0; k < command.size(); ++k)
    if (!std::isfinite(command[k]))
      throw ControlLawError(agent_->name, step, "control law set command '" + behavior_->commands[k] + "' to a non-finite value (" +
                                                    std::to_string(command[k]) + ")");
  return now.idle_until();
}

void ControlLawHost::reset() {
  idle_until_ = -std::numeric_limits<double>::infinity();
  guarded(0, "reset", [&] { law_->reset(); });
}

void ControlLawHost::destroy() {
  if (destroyed_) return;
  destroyed_ = true;
  guarded(0, "destroy", [&] { law_->destroy(); });
}

}  // namespace ascari
