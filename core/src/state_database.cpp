#include "state_database.hpp"

#include <algorithm>

namespace ascari {

StateDatabase::StateDatabase(const WorldConfig& world) : behaviors_(&world.behaviors) {
  std::size_t state_offset = 0, command_offset = 0;
  agents_.reserve(world.agents.size());
  state_at_.push_back(0);
  command_at_.push_back(0);
  for (const AgentConfig& a : world.agents) {
    const BehaviorConfig& b = world.behaviors[a.behavior];
    agents_.push_back({a.name, a.behavior, a.simulated, a.area, a.parameters, state_offset, b.states.size(), command_offset,
                       b.commands.size()});
    by_name_.emplace(a.name, agents_.size() - 1);
    state_offset += b.states.size();
    command_offset += b.commands.size();
    state_at_.push_back(state_offset);
    command_at_.push_back(command_offset);
  }
  states_.assign(state_offset, 0.0);
  commands_.assign(command_offset, 0.0);
  reset(world);
}

std::optional<std::size_t> StateDatabase::find(std::string_view name) const {
  auto it = by_name_.find(std::string(name));
  if (it == by_name_.end()) return std::nullopt;
  return it->second;
}

void StateDatabase::freeze(std::size_t i) {
  frozen_[i] = 1;
  const std::span<double> u = command(i);
  std::fill(u.begin(), u.end(), 0.0);
}

void StateDatabase::reset(const WorldConfig& world) {
  for (std::size_t i = 0; i < agents_.size(); ++i) std::copy(world.agents[i].initial.begin(), world.agents[i].initial.end(), state(i).begin());
  std::fill(commands_.begin(), commands_.end(), 0.0);
  frozen_.assign(agents_.size(), 0);
  set_clock(0, 0.0);
}

}  // namespace ascari
