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

  std::span<double> state(std::size_t i) { return states(i, i + 1); }
  std::span<const double> state(std::size_t i) const { return {states_.data() + state_at_[i], state_at_[i + 1] - state_at_[i]}; }
  std::span<double> command(std::size_t i) { return commands(i, i + 1); }
  std::span<const double> command(std::size_t i) const {
    return {commands_.data() + command_at_[i], command_at_[i + 1] - command_at_[i]};
  }

  // Every agent's state, one after the other: agent i's starts at agent(i).state_offset.
  std::span<const double> all_states() const { return states_; }
  // The states and the commands of agents begin .. end - 1, one after the other.
  std::span<double> states(std::size_t begin, std::size_t end) { return {states_.data() + state_at_[begin], state_at_[end] - state_at_[begin]}; }
  std::span<double> commands(std::size_t begin, std::size_t end) {
    return {commands_.data() + command_at_[begin], command_at_[end] - command_at_[begin]};
  }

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
  // Where agent i's state and commands start, and agent i + 1's: the offsets of AgentInfo,
  // packed, so that a pass over every agent reads 16 bytes per agent rather than its info.
  std::vector<std::size_t> state_at_;
  std::vector<std::size_t> command_at_;
  std::vector<std::uint8_t> frozen_;
  std::uint64_t step_ = 0;
  double time_ = 0.0;
};

}  // namespace ascari
