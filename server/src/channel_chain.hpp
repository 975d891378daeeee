// The COMMUNICATION chains: each loads its stages' channel plugins, checks their parameters
// against what the plugins declare (unknown names are file:line:column errors), initialises
// each with its own seed, and applies the parameter changes stages ask for (schedule's `set`)
// when they come due.
#pragma once

#include "plugin_loader.hpp"
#include "world.hpp"

#include <ascari/filter_module.hpp>

#include <string>
#include <vector>

namespace ascari {

class ChannelChain {
public:
  // `topic` is empty for the default chain, the one of every topic without its own.
  ChannelChain(const WorldConfig& world, const std::vector<ChannelStageConfig>& stages, std::string topic,
               PluginLoader& plugins);  // throws ConfigError

  std::size_t size() const { return stages_.size(); }
  FilterModule& stage(std::size_t k) { return *stages_[k]; }
  // Every stage may forward messages of different senders at once (FilterModule::concurrent_senders()).
  bool concurrent_senders() const;
  // What `set`, errors and statistics call stage k: its `name` in the config, or its plugin's.
  const std::string& name(std::size_t k) const { return names_[k]; }
  const std::string& plugin(std::size_t k) const { return plugins_[k]; }
  const std::string& topic() const { return topic_; }
  // Where the chain is in the config, for messages: "COMMUNICATION" or "COMMUNICATION: TOPIC".
  std::string label() const;
  // Passes the parameter changes due at `time` (for the messages sent then and later) to their
  // stages, in the order they were asked for.
  void apply_changes(double time);

private:
  struct Change {
    double at;
    std::size_t stage;
    Parameters parameters;
  };
  void take_changes(const WorldConfig& world, const std::vector<ChannelStageConfig>& stages, PluginLoader& plugins);

  std::string topic_;
  std::vector<PluginObject<FilterModule>> stages_;
  std::vector<std::string> names_;
  std::vector<std::string> plugins_;
  std::vector<Change> changes_;  // by time, then in the order asked
  std::size_t next_change_ = 0;
};

// Every chain of a world: the default chain first, then each topic's own, in config order.
class ChannelChains {
public:
  ChannelChains(const WorldConfig& world, PluginLoader& plugins);  // throws ConfigError

  std::vector<ChannelChain>& all() { return chains_; }

private:
  std::vector<ChannelChain> chains_;
};

}  // namespace ascari
