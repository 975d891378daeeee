// Runs one world plugin (WORLD_PLUGINS): gives it its setup, hands it every message the agents
// sent on its topics, calls it at each control step, and turns whatever goes wrong inside it
// into a WorldPluginError naming the plugin and the step.
#pragma once

#include "mailbox.hpp"
#include "plugin_loader.hpp"
#include "world.hpp"

#include <ascari/world_plugin.hpp>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace ascari {

class WorldPluginError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

class WorldPluginHost final : public WorldSetup {
public:
  // The index-th of WORLD_PLUGINS; its messages come from sender id `sender` (N + index).
  // Throws ConfigError at its place in the config when it cannot be loaded.
  WorldPluginHost(const WorldConfig& world, std::size_t index, PluginLoader& plugins, const AgentDirectory& senders,
                  TopicDirectory& topics);

  void init();
  // A message agent `sender` sent at a control step: kept for the next update() when the
  // plugin opened its topic.
  void hear(const OutgoingMessage& message, std::uint32_t sender, std::uint64_t sent_step, double sent_at);
  void update(const AgentStates& states);
  void reset();
  void destroy();
  // What it sent during its last update().
  Outbox& outbox() { return mailbox_.outbox; }
  std::uint32_t sender() const { return sender_; }
  // Its name without "world/": in error messages and as the prefix of its metrics.
  std::string label() const { return name_.substr(6); }

  // WorldSetup
  const std::string& name() const override { return name_; }
  const Parameters& parameters() const override { return config_->parameters; }
  const Parameters& world() const override { return world_->world; }
  const std::vector<std::string>& agents() const override { return world_->agent_names; }
  double control_period() const override { return world_->control_period(); }
  std::uint64_t seed() const override { return seed_; }
  MessagePort& messages() override { return port_; }

private:
  // The plugin's port, noting the topics it opens: only those are copied for it.
  class Port final : public MessagePort {
  public:
    Port(const AgentDirectory& senders, TopicDirectory& topics, std::uint32_t self, Mailbox& mailbox)
        : inner_(senders, topics, self, mailbox), topics_(&topics) {}
    std::uint32_t open_topic(std::string_view topic, const TypeTag& type) override;
    void send(std::uint32_t topic, std::span<const std::string> to, std::span<const std::uint8_t> bytes) override {
      inner_.send(topic, to, bytes);
    }
    std::span<const IncomingMessage> take(std::uint32_t topic) override { return inner_.take(topic); }
    void accept() { inner_.accept(); }
    bool listens_to(std::uint32_t topic) const;

  private:
    MailboxPort inner_;
    TopicDirectory* topics_;
    std::vector<std::uint32_t> heard_;  // TopicDirectory numbers, sorted
  };
  template <class Call>
  void guarded(std::uint64_t step, const char* phase, Call&& call);

  const WorldConfig* world_;
  const ChannelStageConfig* config_;
  const AgentDirectory* senders_;
  std::string name_;
  std::uint32_t sender_;
  std::uint64_t seed_;
  Mailbox mailbox_;
  Port port_;
  InboxFiller inbox_;
  PluginObject<WorldPlugin> plugin_;
  bool destroyed_ = false;
};

}  // namespace ascari
