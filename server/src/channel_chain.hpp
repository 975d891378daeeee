// The COMMUNICATION chain: loads each stage's channel plugin, checks its parameters against
// what the plugin declares (unknown names are file:line:column errors), and initialises it
// with its own seed.
#pragma once

#include "plugin_loader.hpp"
#include "world.hpp"

#include <ascari/filter_module.hpp>

#include <string>
#include <vector>

namespace ascari {

class ChannelChain {
public:
  ChannelChain(const WorldConfig& world, PluginLoader& plugins);  // throws ConfigError

  std::size_t size() const { return stages_.size(); }
  FilterModule& stage(std::size_t k) { return *stages_[k]; }
  const std::string& name(std::size_t k) const { return names_[k]; }

private:
  std::vector<PluginObject<FilterModule>> stages_;
  std::vector<std::string> names_;
};

}  // namespace ascari
