#include "channel_chain.hpp"

#include "random.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <map>

namespace ascari {

namespace {
std::string listed(const std::vector<std::string>& names) { return fmt::format("{}", fmt::join(names, ", ")); }

std::vector<std::string> parameter_names(const PluginDescription& description) {
  std::vector<std::string> known;
  for (const ParameterDescription& p : description.parameters) known.push_back(p.name);
  return known;
}

// The default chain's seeds are those of a world with a single chain.
std::uint64_t stage_seed(const WorldConfig& world, const std::string& topic, std::size_t k, const std::string& plugin) {
  const std::string place = (topic.empty() ? "" : "topic/" + topic + "/") + std::to_string(k) + "/" + plugin;
  return derive_seed(world.seed, "channel/" + place);
}

// init(), with what it throws turned into an error at the stage's place in the config.
void initialise(FilterModule& stage, const ChannelSetup& setup, const ChannelStageConfig& config, const std::string& plugin) {
  try {
    stage.init(setup);
  } catch (const ParameterError& e) {
    throw ConfigError(e.what());
  } catch (const std::exception& e) {
    throw ConfigError(config.where, "channel '" + plugin + "': " + e.what());
  }
}
}  // namespace

ChannelChain::ChannelChain(const WorldConfig& world, const std::vector<ChannelStageConfig>& stages, std::string topic,
                           PluginLoader& plugins)
    : topic_(std::move(topic)) {
  for (std::size_t k = 0; k < stages.size(); ++k) {
    const ChannelStageConfig& config = stages[k];
    std::shared_ptr<PluginLibrary> library;
    try {
      library = plugins.open(config.plugin, PluginKind::channel);
    } catch (const PluginError& e) {
      throw ConfigError(config.where, label() + ": " + e.what());
    }
    const PluginDescription& description = library->description();
    const std::vector<std::string> known = parameter_names(description);
    for (const auto& [key, where] : config.keys)
      if (std::find(known.begin(), known.end(), key) == known.end()) {
        const std::string hint = closest_match(key, known);
        throw ConfigError(where, "channel '" + description.name + "' has no parameter '" + key + "' (" +
                                     (known.empty() ? std::string("it takes none") : "parameters: " + listed(known)) + ")" +
                                     (hint.empty() ? "" : "; did you mean '" + hint + "'?"));
      }
    PluginObject<FilterModule> stage = plugins.create<FilterModule>(config.plugin);
    initialise(*stage, {config.parameters, stage_seed(world, topic_, k, description.name), world.time_step, world.agents.size()},
               config, description.name);
    stages_.push_back(std::move(stage));
    names_.push_back(config.name.empty() ? description.name : config.name);
    plugins_.push_back(description.name);
  }
  take_changes(world, stages, plugins);
}

// Each change is tried at load on a stand-in of its stage (the same plugin and config, with
// every earlier change to it applied first), so that a value the stage refuses fails here, at
// its place in the config, and not in the middle of a run.
void ChannelChain::take_changes(const WorldConfig& world, const std::vector<ChannelStageConfig>& stages, PluginLoader& plugins) {
  std::map<std::size_t, PluginObject<FilterModule>> stand_ins;
  for (std::size_t asker = 0; asker < stages_.size(); ++asker) {
    std::vector<ParameterChange> asked;
    try {
      asked = stages_[asker]->parameter_changes();
    } catch (const std::exception& e) {
      throw ConfigError(stages[asker].where, "channel '" + names_[asker] + "': " + e.what());
    }
    for (ParameterChange& change : asked) {
      const std::string& where = change.parameters.value().where();
      const auto fail = [&](const std::string& message) -> ConfigError {
        if (where.empty()) return ConfigError(stages[asker].where, "channel '" + names_[asker] + "': " + message);
        return ConfigError(where + ": " + message);
      };
      std::vector<std::size_t> targets;
      for (std::size_t k = 0; k < names_.size(); ++k)
        if (names_[k] == change.stage) targets.push_back(k);
      if (targets.empty())
        throw fail("no stage '" + change.stage + "' in " + label() + " (stages: " + listed(names_) + ")");
      if (targets.size() > 1)
        throw fail("'" + change.stage + "' is more than one stage of " + label() +
                   ": which one is meant is unclear (give each a `name` and set it by that)");
      const std::size_t target = targets.front();
      const std::vector<std::string> known = parameter_names(plugins.open(stages[target].plugin, PluginKind::channel)->description());
      for (const std::string& key : change.parameters.keys())
        if (std::find(known.begin(), known.end(), key) == known.end())
          throw fail("channel '" + change.stage + "' has no parameter '" + key + "' (parameters: " + listed(known) + ")");
      PluginObject<FilterModule>& stand_in = stand_ins[target];
      if (!stand_in) {
        stand_in = plugins.create<FilterModule>(stages[target].plugin);
        initialise(*stand_in, {stages[target].parameters, 0, world.time_step, world.agents.size()}, stages[target], plugins_[target]);
      }
      try {
        stand_in->change(change.parameters);
      } catch (const ParameterError& e) {
        throw ConfigError(e.what());
      } catch (const std::exception& e) {
        throw fail("channel '" + change.stage + "': " + e.what());
      }
      changes_.push_back({change.at, target, std::move(change.parameters)});
    }
  }
  std::stable_sort(changes_.begin(), changes_.end(), [](const Change& a, const Change& b) { return a.at < b.at; });
}

std::string ChannelChain::label() const { return topic_.empty() ? "COMMUNICATION" : "COMMUNICATION: " + topic_; }

void ChannelChain::apply_changes(double time) {
  for (; next_change_ < changes_.size() && changes_[next_change_].at <= time; ++next_change_) {
    const Change& c = changes_[next_change_];
    stages_[c.stage]->change(c.parameters);
  }
}

ChannelChains::ChannelChains(const WorldConfig& world, PluginLoader& plugins) {
  chains_.emplace_back(world, world.communication, std::string(), plugins);
  for (const TopicChannelConfig& t : world.topic_communication) chains_.emplace_back(world, t.stages, t.topic, plugins);
}

bool ChannelChain::concurrent_senders() const {
  return std::all_of(stages_.begin(), stages_.end(), [](const PluginObject<FilterModule>& s) { return s->concurrent_senders(); });
}

}  // namespace ascari
