// Placeholder: being written.
#include <ascari/world_plugin.hpp>

class Placeholder : public ascari::WorldPlugin {
public:
  static ascari::PluginDescription describe() { return {"traffic_map", "0.1", "being written", {}}; }
};
ASCARI_PLUGIN(Placeholder)
