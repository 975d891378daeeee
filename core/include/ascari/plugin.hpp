// How a plugin describes and exports itself. A plugin .so holds one class derived from
// ascari::ControlLaw, ascari::Dynamics, ascari::ChannelStage or ascari::WorldPlugin, with a static
// describe(), exported with one line:
//
//   class GoToGoal : public ascari::ControlLaw {
//   public:
//     static ascari::PluginDescription describe() {
//       return {"go_to_goal", "1.0", "Drives a unicycle to a goal point",
//               {{"goal", "", "goal point [x, y] (required)"}, {"k_v", "1.0", "speed gain"}}};
//     }
//     ...
//   };
//   ASCARI_PLUGIN(GoToGoal)
//
// The macro emits a single extern "C" entry point; the host checks its ABI version before
// touching anything else, so a plugin built against another ASCARI is refused, not misread.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

// Bumped whenever a type that crosses the plugin boundary changes layout or meaning.
#define ASCARI_PLUGIN_ABI_VERSION 8u

namespace ascari {

struct ParameterDescription {
  std::string name;
  std::string default_value;  // empty: required
  std::string help;
};

struct PluginDescription {
  std::string name;
  std::string version;
  std::string description;
  std::vector<ParameterDescription> parameters;
};

enum class PluginKind : std::uint32_t { control_law = 1, dynamics = 2, channel = 3, world = 4 };

// The one symbol a plugin exports. Plain C layout up to abi_version so that any host can read
// the version of any plugin.
struct PluginEntry {
  std::uint32_t abi_version;
  PluginKind kind;
  PluginDescription (*describe)();
  void* (*create)();           // returns the Base* of the plugin's kind, as void*
  void (*destroy)(void* base);  // deletes what create() returned
};

}  // namespace ascari

#define ASCARI_PLUGIN_ENTRY_SYMBOL "ascari_plugin_entry"

#define ASCARI_PLUGIN(Class)                                                                    \
  extern "C" __attribute__((visibility("default"))) const ::ascari::PluginEntry* ascari_plugin_entry() { \
    using Base = typename Class::PluginBase;                                                     \
    static const ::ascari::PluginEntry entry{                                                    \
        ASCARI_PLUGIN_ABI_VERSION, Base::plugin_kind, &Class::describe,                          \
        []() -> void* { return static_cast<Base*>(new Class()); },                               \
        [](void* base) { delete static_cast<Base*>(base); }};                                    \
    return &entry;                                                                               \
  }
