// A world plugin for the engine's tests: hears every agent's "chat" messages (whatever the
// channel does to them), and at each control step publishes an Echo to every agent (or to
// the agents of parameter `to`), with the true x of the first agent; draws a circle there.
// Metric chats_heard. Parameter fail_at_step: throws in update() at that step.
#include "world_messages.hpp"

#include <ascari/transceiver.hpp>
#include <ascari/world_plugin.hpp>

#include <memory>
#include <stdexcept>

namespace {

class EchoWorld : public ascari::WorldPlugin {
public:
  static ascari::PluginDescription describe() {
    return {"echo_world", "1", "echoes what the agents chat about", {{"to", "", "agents to echo to (default: all)"}, {"fail_at_step", "-1", ""}}};
  }
  void init(ascari::WorldSetup& world) override {
    world_ = &world;
    chats_ = std::make_unique<ascari::Receiver<ascari_test::Chat>>(world, "chat");
    echo_ = std::make_unique<ascari::Sender<ascari_test::Echo>>(world, "echo");
    to_ = world.parameters().get("to", std::vector<std::string>{});
    fail_at_ = world.parameters().get("fail_at_step", -1LL);
    if (world.name() != "world/echo_world") throw std::runtime_error("named " + world.name());
  }
  void update(const ascari::AgentStates& states) override {
    if (static_cast<long long>(states.step) == fail_at_) throw std::runtime_error("asked to fail");
    heard_ += chats_->receive().size();
    world_->metrics().set("chats_heard", static_cast<double>(heard_));
    const ascari_test::Echo echo{states.step, heard_, states.agents.front().x};
    if (to_.empty()) echo_->send(echo);
    else echo_->send_to(to_, echo);
    ascari::Drawing& d = world_->drawings().layer("first");
    d.clear();
    d.circle({states.agents.front().x, states.agents.front().y}, 0.5);
  }

private:
  ascari::WorldSetup* world_ = nullptr;
  std::unique_ptr<ascari::Receiver<ascari_test::Chat>> chats_;
  std::unique_ptr<ascari::Sender<ascari_test::Echo>> echo_;
  std::vector<std::string> to_;
  long long fail_at_ = -1;
  std::uint64_t heard_ = 0;
};

}  // namespace

ASCARI_PLUGIN(EchoWorld)
