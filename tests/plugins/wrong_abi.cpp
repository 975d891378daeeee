// Exports the entry point with an ABI version no host has.
#include <ascari/control_law.hpp>

extern "C" __attribute__((visibility("default"))) const ascari::PluginEntry* ascari_plugin_entry() {
  static const ascari::PluginEntry entry{ASCARI_PLUGIN_ABI_VERSION + 1000, ascari::PluginKind::control_law, nullptr, nullptr,
                                         nullptr};
  return &entry;
}
