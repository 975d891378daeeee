// The agent-state database: the server's single source of truth for every agent's state
// vector, last command, name, behaviour, simulated flag, communication area and parameters.
// Channel plugins and observers read it through a const reference (a snapshot between steps).
#pragma once

#include "world.hpp"

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace ascari {

struct AgentInfo {
  std::string name;
  std::size_t behavior;
  bool simulated;
  CommunicationArea area;
  Parameters parameters;
  std::size_t state_offset;
  std::size_t state_count;
  std::size_t command_offset;
  std::size_t command_count;
};

class StateDatabase {
public:
  explicit StateDatabase(const WorldConfig& world);

  std::size_t size() const { return agents_.size(); }
  const AgentInfo& agent(std::size_t i) const { return agents_[i]; }
  std::optional<std::size_t> find(std::string_view name) const;
  const std::vector<std::string>& state_names(std::size_t i) const { return (*behaviors_)[agents_[i].behavior].states; }
  const std::vector<std::string>& command_names(std::size_t i) const { return (*behaviors_)[agents_[i].behavior].commands; }

  std::span<double> state(std::size_t i) { return {states_.data() + agents_[i].state_offset, agents_[i].state_count}; }
  std::span<const double> state(std::size_t i) const { return {states_.data() + agents_[i].state_offset, agents_[i].state_count}; }
  std::span<double> command(std::size_t i) { return {commands_.data() + agents_[i].command_offset, agents_[i].command_count}; }
  std::span<const double> command(std::size_t i) const {
    return {commands_.data() + agents_[i].command_offset, agents_[i].command_count};
  }

  // Every agent's state, one after the other: agent i's starts at agent(i).state_offset.
  std::span<const double> all_states() const { return states_; }

  // A frozen agent keeps its last state and zero commands: its process was lost and the
  // world goes on without it (ON_AGENT_FAILURE: freeze).
  bool frozen(std::size_t i) const { return frozen_[i] != 0; }
  void freeze(std::size_t i);

  std::uint64_t step() const { return step_; }
  double time() const { return time_; }
  void set_clock(std::uint64_t step, double time) {
    step_ = step;
    time_ = time;
  }

  // Back to the initial states, zero commands, nobody frozen, step 0.
  void reset(const WorldConfig& world);

private:
  const std::vector<BehaviorConfig>* behaviors_;
  std::vector<AgentInfo> agents_;
  std::unordered_map<std::string, std::size_t> by_name_;
  std::vector<double> states_;
  std::vector<double> commands_;
  std::vector<std::uint8_t> frozen_;
  std::uint64_t step_ = 0;
  double time_ = 0.0;
};

}  // namespace ascari
