// An agent's mail for one control step, and the MessagePort that transceivers use over it.
// The same classes serve agents hosted in the server and agents in their own process: only
// who fills the inbox and empties the outbox differs (the engine's router, or the frames).
#pragma once

#include "wire_format.hpp"

#include <ascari/message_port.hpp>

#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

namespace ascari {

// A message on its way: stored once, shared by every receiver it is delivered to.
struct SharedMessage {
  std::uint32_t sender = 0;
  std::string topic;
  std::uint64_t type_hash = 0;
  std::string type_name;
  double sent_at = 0;
  std::uint64_t sent_step = 0;
  std::vector<std::uint8_t> bytes;
};

struct InboxEntry {
  std::shared_ptr<const SharedMessage> message;
  double delivered_at = 0;
};

struct Mailbox {
  std::vector<InboxEntry> inbox;       // due at this control step, filled before the control law runs
  std::vector<wire::Outgoing> outbox;  // sent during this control step
};

// The names of all agents by id, and ids by name: shared, read-only once built.
class AgentDirectory {
public:
  explicit AgentDirectory(std::vector<std::string> names);
  const std::string& name(std::uint32_t id) const { return names_[id]; }
  const std::uint32_t* find(std::string_view name) const;
  std::size_t size() const { return names_.size(); }

private:
  std::vector<std::string> names_;
  std::unordered_map<std::string, std::uint32_t> ids_;
};

class MailboxPort final : public MessagePort {
public:
  MailboxPort(const AgentDirectory& directory, std::uint32_t self, Mailbox& mailbox);

  // At the start of a control step: the mailbox's inbox becomes readable (and the messages
  // taken at the previous step are released).
  void accept();

  std::uint32_t open_topic(std::string_view topic, const TypeTag& type) override;
  void send(std::uint32_t topic, std::span<const std::string> to, std::span<const std::uint8_t> bytes) override;
  std::vector<IncomingMessage> take(std::uint32_t topic) override;

private:
  struct Topic {
    std::string name;
    TypeTag type;
    std::vector<InboxEntry> unread;
    std::vector<InboxEntry> taken;  // returned by the last take(), alive until the next take() or accept()
  };
  Topic* find_topic(std::string_view name);

  const AgentDirectory* directory_;
  std::uint32_t self_;
  Mailbox* mailbox_;
  std::vector<Topic> topics_;
};

}  // namespace ascari
