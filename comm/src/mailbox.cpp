#include "mailbox.hpp"

#include <stdexcept>

namespace ascari {

AgentDirectory::AgentDirectory(std::vector<std::string> names) : names_(std::move(names)) {
  for (std::uint32_t i = 0; i < names_.size(); ++i) ids_.emplace(names_[i], i);
}

const std::uint32_t* AgentDirectory::find(std::string_view name) const {
  const auto it = ids_.find(std::string(name));
  return it == ids_.end() ? nullptr : &it->second;
}

MailboxPort::MailboxPort(const AgentDirectory& directory, std::uint32_t self, Mailbox& mailbox)
    : directory_(&directory), self_(self), mailbox_(&mailbox) {}

MailboxPort::Topic* MailboxPort::find_topic(std::string_view name) {
  for (Topic& t : topics_)
    if (t.name == name) return &t;
  return nullptr;
}

std::uint32_t MailboxPort::open_topic(std::string_view topic, const TypeTag& type) {
  if (Topic* t = find_topic(topic)) {
    if (t->type.hash != type.hash)
      throw std::invalid_argument("agent '" + directory_->name(self_) + "' already uses topic '" + std::string(topic) +
                                  "' with messages of type '" + t->type.name + "', not '" + type.name + "'");
    return static_cast<std::uint32_t>(t - topics_.data());
  }
  topics_.push_back({std::string(topic), type, {}, {}});
  return static_cast<std::uint32_t>(topics_.size() - 1);
}

void MailboxPort::send(std::uint32_t topic, std::span<const std::string> to, std::span<const std::uint8_t> bytes) {
  const Topic& t = topics_.at(topic);
  wire::Outgoing& out = mailbox_->outbox.emplace_back();
  out.topic = t.name;
  out.type_hash = t.type.hash;
  out.type_name = t.type.name;
  out.broadcast = to.empty();
  for (const std::string& name : to) {
    const std::uint32_t* id = directory_->find(name);
    if (!id) {
      mailbox_->outbox.pop_back();
      throw std::invalid_argument("topic '" + t.name + "': no agent '" + name + "' to send to");
    }
    out.to.push_back(*id);
  }
  out.bytes.assign(bytes.begin(), bytes.end());
}

void MailboxPort::accept() {
  for (Topic& t : topics_) t.taken.clear();
  for (InboxEntry& e : mailbox_->inbox)
    if (Topic* t = find_topic(e.message->topic)) t->unread.push_back(std::move(e));
  // Messages on topics this agent has no receiver for reached it, and are not kept.
  mailbox_->inbox.clear();
}

std::vector<IncomingMessage> MailboxPort::take(std::uint32_t topic) {
  Topic& t = topics_.at(topic);
  t.taken.clear();
  for (InboxEntry& e : t.unread) {
    const SharedMessage& m = *e.message;
    if (m.type_hash != t.type.hash)
      throw std::runtime_error("topic '" + t.name + "': a message from '" + directory_->name(m.sender) + "' has type '" +
                               m.type_name + "', but agent '" + directory_->name(self_) + "' receives '" + t.type.name + "'");
    t.taken.push_back(std::move(e));
  }
  t.unread.clear();
  std::vector<IncomingMessage> out;
  out.reserve(t.taken.size());
  for (const InboxEntry& e : t.taken) {
    const SharedMessage& m = *e.message;
    out.push_back({m.sender, directory_->name(m.sender), m.sent_at, e.delivered_at, m.type_hash, m.type_name, m.bytes});
  }
  return out;
}

}  // namespace ascari
