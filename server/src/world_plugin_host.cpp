#include "world_plugin_host.hpp"

#include "random.hpp"

#include <algorithm>

namespace ascari {

std::uint32_t WorldPluginHost::Port::open_topic(std::string_view topic, const TypeTag& type) {
  const std::uint32_t id = inner_.open_topic(topic, type);
  const std::uint32_t number = topics_->intern(topic);
  const auto at = std::lower_bound(heard_.begin(), heard_.end(), number);
  if (at == heard_.end() || *at != number) heard_.insert(at, number);
  return id;
}

bool WorldPluginHost::Port::listens_to(std::uint32_t topic) const { return std::binary_search(heard_.begin(), heard_.end(), topic); }

WorldPluginHost::WorldPluginHost(const WorldConfig& world, std::size_t index, PluginLoader& plugins, const AgentDirectory& senders,
                                 TopicDirectory& topics)
    : world_(&world), config_(&world.world_plugins.at(index)), senders_(&senders),
      name_(world.sender_names.at(world.agents.size() + index)), sender_(static_cast<std::uint32_t>(world.agents.size() + index)),
      seed_(derive_seed(world.seed, name_)), port_(senders, topics, sender_, mailbox_) {
  try {
    plugin_ = plugins.create<WorldPlugin>(config_->plugin);
  } catch (const PluginError& e) {
    throw ConfigError(config_->where, "WORLD_PLUGINS: '" + config_->plugin + "': " + e.what());
  }
}

template <class Call>
void WorldPluginHost::guarded(std::uint64_t step, const char* phase, Call&& call) {
  try {
    call();
  } catch (const std::exception& e) {
    throw WorldPluginError("world plugin '" + label() + "', step " + std::to_string(step) + ": failed in " + phase + ": " + e.what());
  } catch (...) {
    throw WorldPluginError("world plugin '" + label() + "', step " + std::to_string(step) + ": failed in " + phase +
                           " with a non-standard exception");
  }
}

void WorldPluginHost::init() {
  guarded(0, "init", [&] { plugin_->init(*this); });
}

void WorldPluginHost::hear(const OutgoingMessage& message, std::uint32_t sender, std::uint64_t sent_step, double sent_at) {
  if (!port_.listens_to(message.topic)) return;
  auto copy = std::make_shared<SharedMessage>();
  copy->sender = sender;
  copy->topic = message.topic;
  copy->type_hash = message.type_hash;
  copy->sent_at = sent_at;
  copy->sent_step = sent_step;
  copy->bytes = message.bytes;
  // Readable at the next control step, as between agents.
  inbox_.add(std::move(copy), sent_at + world_->control_period(), *senders_);
}

void WorldPluginHost::update(const AgentStates& states) {
  inbox_.hand_over(mailbox_);
  port_.accept();
  guarded(states.step, "update", [&] { plugin_->update(states); });
}

void WorldPluginHost::reset() {
  guarded(0, "reset", [&] { plugin_->reset(); });
}

void WorldPluginHost::destroy() {
  if (destroyed_) return;
  destroyed_ = true;
  guarded(0, "destroy", [&] { plugin_->destroy(); });
}

}  // namespace ascari
