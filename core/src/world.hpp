// The world as the config file describes it: behaviours with their dynamics, agents with
// their initial states and parameters, and the simulation settings. Loading checks
// everything, so that a run never starts on a config that cannot work.
#pragma once

#include "diagnostics.hpp"
#include "expression.hpp"

#include <ascari/obstacle.hpp>
#include <ascari/value.hpp>

#include <array>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace ascari {

enum class Integrator { euler, rk4 };

struct CommunicationArea {
  double radius = std::numeric_limits<double>::infinity();  // circle(R); infinite when not given
  std::string text;
};

struct BehaviorConfig {
  std::string name;
  std::vector<std::string> states;
  std::vector<std::string> commands;
  std::vector<std::string> equations;           // DYNAMIC_MAP, aligned with states
  std::vector<SourceLocation> equation_where;   // where each equation's text starts
  std::string dynamics_plugin;                  // or a dynamics plugin instead of equations
  SourceLocation dynamics_where;
  SourceLocation where;
};

struct AgentConfig {
  std::string name;
  std::size_t behavior = 0;  // index into WorldConfig::behaviors
  std::vector<double> initial;
  bool simulated = true;  // SIMULATED: 0 - a real robot, running its own agent process in real time
  std::string address;    // ADDRESS: a real agent's UDP endpoint HOST:PORT for messages; empty: none
  SourceLocation address_where;
  std::optional<Parameters> robot;  // ROBOT: how a real agent drives its robot; none: it emulates one
  CommunicationArea area;
  bool process = false;    // PROCESS: process - the control law runs in an ascari-agent process
  std::string controller;  // empty: no control law, commands stay zero
  SourceLocation controller_where;
  Parameters parameters;
  std::uint64_t seed = 0;  // for the agent's control law
  SourceLocation where;
};

// One stage of the COMMUNICATION chain: a channel plugin and its parameters.
struct ChannelStageConfig {
  std::string plugin;
  SourceLocation where;  // of the plugin name
  std::string name;      // a channel stage's `name`, by which `set` and the statistics call it; empty: its plugin's
  Parameters parameters;
  std::vector<std::pair<std::string, SourceLocation>> keys;  // each parameter key and where it is
};

// A topic with a chain of its own (COMMUNICATION given per topic).
struct TopicChannelConfig {
  std::string topic;
  SourceLocation where;  // of the topic's key
  std::vector<ChannelStageConfig> stages;  // empty: ideal delivery on this topic
};

struct WorldConfig {
  std::string file;                 // as named by the user, for messages
  std::filesystem::path directory;  // the config's folder, first in the plugin search path
  double time_step = 0.001;
  Integrator integrator = Integrator::euler;
  std::uint64_t seed = 0;
  std::optional<double> duration;
  std::uint64_t control_every = 1;  // CONTROL_PERIOD in steps
  std::uint64_t record_every = 1;   // RECORD_PERIOD in steps
  double state_timeout = 0.5;       // STATE_TIMEOUT: seconds without a state report before a real agent is stale
  std::optional<double> collision_distance;  // COLLISION_DISTANCE: agents closer than this collide
  std::string on_agent_failure = "stop";  // ON_AGENT_FAILURE: stop | freeze
  NamedValues constants;            // numeric world variables, usable in expressions
  Parameters world;                 // every world variable
  std::vector<BehaviorConfig> behaviors;
  std::vector<AgentConfig> agents;
  std::vector<std::string> agent_names;  // of `agents`, in order: what AgentSetup::agents() shows
  // Whom messages can come from: the agents, then each world plugin as "world/PLUGIN".
  std::vector<std::string> sender_names;
  std::vector<ChannelStageConfig> communication;  // the chain of every topic without its own; empty: ideal delivery
  std::vector<TopicChannelConfig> topic_communication;  // the topics with their own chain
  std::vector<ChannelStageConfig> world_plugins;  // WORLD_PLUGINS, the same shape: a plugin and its parameters
  std::vector<Obstacle> obstacles;
  std::vector<std::string> warnings;  // "file:line:column: warning: ..."

  // The chain whose filter observers draw as links: the default chain, or without stages in it
  // the first topic's that has some. Its index counts the default chain as 0 and the k-th of
  // topic_communication as k + 1.
  const std::vector<ChannelStageConfig>& linked_chain() const;
  std::size_t linked_chain_index() const;
  double control_period() const { return static_cast<double>(control_every) * time_step; }
  std::uint64_t steps_for(double seconds) const;
  // Union of the state names of the agents' behaviours, in order of first appearance.
  std::vector<std::string> all_state_names() const;
};

struct LoadOverrides {
  std::optional<std::uint64_t> seed;  // replaces SEED (it drives rand() in INITIAL and parameters)
};

// Which agents run in agent processes: the config's PROCESS, or an override "all", "none" or
// "NAME,NAME,..." (--process-agents); never a real agent. Throws std::invalid_argument for a
// name the world lacks or a real agent named.
std::vector<bool> process_agents(const WorldConfig& world, const std::string& override_list);

// Both throw ConfigError naming file:line:column.
WorldConfig load_world_file(const std::filesystem::path& file, const LoadOverrides& overrides = {});
WorldConfig parse_world(const std::string& yaml_text, const std::string& file_label,
                        const std::filesystem::path& directory, const LoadOverrides& overrides = {});

}  // namespace ascari
