// ideal: the reference channel. Every message reaches every receiver the stages before it
// let through, unchanged, at the next control step (the router's minimum of one step).
// Having it in the chain is the same as having no COMMUNICATION key; it is the smallest
// complete channel plugin, the starting point for writing one (docs/writing-a-channel-plugin.md).
//
//   COMMUNICATION:
//   - plugin: ideal
#include <ascari/filter_module.hpp>

namespace {

class Ideal : public ascari::FilterModule {
public:
  static ascari::PluginDescription describe() {
    return {"ideal", "1.0", "Lets every message through unchanged: the reference channel (no parameters).", {}};
  }
  // The defaults of FilterModule (restrict nobody, never drop, never delay) are the ideal channel.
  bool concurrent_senders() const override { return true; }  // nothing to share
};

}  // namespace

ASCARI_PLUGIN(Ideal)
