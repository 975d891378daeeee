#include "channel_chain.hpp"

#include "random.hpp"

namespace ascari {

ChannelChain::ChannelChain(const WorldConfig& world, PluginLoader& plugins) {
  for (std::size_t k = 0; k < world.communication.size(); ++k) {
    const ChannelStageConfig& config = world.communication[k];
    std::shared_ptr<PluginLibrary> library;
    try {
      library = plugins.open(config.plugin, PluginKind::channel);
    } catch (const PluginError& e) {
      throw ConfigError(config.where, std::string("COMMUNICATION: ") + e.what());
    }
    const PluginDescription& description = library->description();
    std::vector<std::string> known;
    for (const ParameterDescription& p : description.parameters) known.push_back(p.name);
    for (const auto& [key, where] : config.keys)
      if (std::find(known.begin(), known.end(), key) == known.end()) {
        std::string list;
        for (const std::string& n : known) list += (list.empty() ? "" : ", ") + n;
        const std::string hint = closest_match(key, known);
        throw ConfigError(where, "channel '" + description.name + "' has no parameter '" + key + "' (" +
                                     (known.empty() ? std::string("it takes none") : "parameters: " + list) + ")" +
                                     (hint.empty() ? "" : "; did you mean '" + hint + "'?"));
      }
    PluginObject<FilterModule> stage = plugins.create<FilterModule>(config.plugin);
    ChannelSetup setup{config.parameters, derive_seed(world.seed, "channel/" + std::to_string(k) + "/" + description.name),
                       world.time_step, world.agents.size()};
    try {
      stage->init(setup);
    } catch (const ParameterError& e) {
      throw ConfigError(e.what());
    } catch (const std::exception& e) {
      throw ConfigError(config.where, "channel '" + description.name + "': " + e.what());
    }
    stages_.push_back(std::move(stage));
    names_.push_back(description.name);
  }
}

}  // namespace ascari
