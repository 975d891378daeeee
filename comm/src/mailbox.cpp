#include "mailbox.hpp"

#include <algorithm>
#include <stdexcept>

namespace ascari {

AgentDirectory::AgentDirectory(std::vector<std::string> names) : names_(std::move(names)) {
  for (std::uint32_t i = 0; i < names_.size(); ++i) ids_.emplace(names_[i], i);
}

const std::uint32_t* AgentDirectory::find(std::string_view name) const {
  const auto it = ids_.find(std::string(name));
  return it == ids_.end() ? nullptr : &it->second;
}

std::uint32_t TopicDirectory::intern(std::string_view topic) {
  const std::lock_guard lock(mutex_);
  if (const auto it = ids_.find(topic); it != ids_.end()) return it->second;
  const auto id = static_cast<std::uint32_t>(names_.size());
  ids_.emplace(names_.emplace_back(topic), id);
  return id;
}

std::string_view TopicDirectory::name(std::uint32_t topic) const {
  const std::lock_guard lock(mutex_);
  return names_.at(topic);
}

void TopicDirectory::add_type(const TypeTag& type) {
  const std::lock_guard lock(mutex_);
  types_.try_emplace(type.hash, type.name);
}

std::string_view TopicDirectory::type_name(std::uint64_t hash) const {
  const std::lock_guard lock(mutex_);
  const auto it = types_.find(hash);
  return it != types_.end() ? std::string_view(it->second) : std::string_view("unknown type");
}

IncomingMessage incoming(const SharedMessage& message, double delivered_at, const AgentDirectory& agents, const Reception& reception) {
  return {message.sender, message.topic, agents.name(message.sender), message.sent_at, delivered_at, message.bytes, message.type_hash,
          reception};
}

void InboxFiller::add(MessageOwner message, double delivered_at, const AgentDirectory& agents, const Reception& reception) {
  start_filling();
  const IncomingMessage view = incoming(*message, delivered_at, agents, reception);
  lists_[filling_].add(view, std::move(message));
}

void InboxFiller::hand_over(Mailbox& mailbox) {
  start_filling();
  const MessageList& filled = lists_[filling_];
  mailbox.inbox = {filled.messages(), filled.owners()};
  started_ = false;
}

// The list reused is the one handed over two steps ago, which the port has sorted since.
void InboxFiller::start_filling() {
  if (started_) return;
  started_ = true;
  filling_ ^= 1;
  lists_[filling_].clear();
}

OutgoingMessage& Outbox::add() {
  if (size_ == messages_.size()) messages_.emplace_back();
  OutgoingMessage& m = messages_[size_++];
  m.to.clear();
  m.bytes.clear();
  return m;
}

MailboxPort::MailboxPort(const AgentDirectory& agents, TopicDirectory& topics, std::uint32_t self, Mailbox& mailbox)
    : mailbox_(&mailbox), agents_(&agents), topics_(&topics), self_(self) {}

std::uint32_t MailboxPort::open_topic(std::string_view topic, const TypeTag& type) {
  const std::uint32_t id = topics_->intern(topic);
  for (const Topic& t : open_)
    if (t.id == id) {
      if (t.type.hash != type.hash)
        throw std::invalid_argument("agent '" + agents_->name(self_) + "' already uses topic '" + std::string(topic) +
                                    "' with messages of type '" + t.type.name + "', not '" + type.name + "'");
      return static_cast<std::uint32_t>(&t - open_.data());
    }
  topics_->add_type(type);
  if (open_.empty()) {
    first_topic_ = id;
    first_type_hash_ = type.hash;
  }
  open_.push_back({id, type, {}, {}});
  opened_ = static_cast<std::uint8_t>(std::min<std::size_t>(open_.size(), 2));
  return static_cast<std::uint32_t>(open_.size() - 1);
}

void MailboxPort::send(std::uint32_t topic, std::span<const std::string> to, std::span<const std::uint8_t> bytes) {
  check_opened(topic, "send");
  // The first topic's number and type from the port's own line, not from open_ (apart, a
  // cache miss with thousands of agents).
  const bool first = topic == 0;
  const std::uint32_t topic_id = first ? first_topic_ : open_[topic].id;
  OutgoingMessage& out = mailbox_->outbox.add();
  out.topic = topic_id;
  out.type_hash = first ? first_type_hash_ : open_[topic].type.hash;
  out.broadcast = to.empty();
  for (const std::string& name : to) {
    const std::uint32_t* id = agents_->find(name);
    if (!id) {
      mailbox_->outbox.pop_back();
      throw std::invalid_argument("topic '" + std::string(topics_->name(topic_id)) + "': no agent '" + name + "' to send to");
    }
    out.to.push_back(*id);
  }
  out.bytes.assign(bytes.begin(), bytes.end());
}

void MailboxPort::accept() {
  // Most agents have no mail at most steps: their topics are not even looked at, and their
  // mailbox is only read (a line that stays clean needs no writing back).
  if (!holding_ && mailbox_->inbox.empty()) return;
  const Inbox inbox = mailbox_->inbox;
  mailbox_->inbox = {};
  // Nothing in any topic's lists (an agent with one topic, which takes its mail at every
  // step): they are not looked at either (they lie apart from the port, a cache miss each
  // with thousands of agents).
  if (holding_) {
    if (topics_hold_)
      for (Topic& t : open_) t.taken.clear();
    // Delivered at the last step and not taken: its producer keeps it until now.
    if (!fresh_taken_) sort_into_topics(fresh_);
  }
  fresh_ = {};
  fresh_taken_ = false;
  const bool all_for_the_only_topic =
      opened_ == 1 && (!topics_hold_ || open_[0].unread.empty()) &&
      std::all_of(inbox.messages.begin(), inbox.messages.end(), [&](const IncomingMessage& m) { return m.topic == first_topic_; });
  if (all_for_the_only_topic) {
    fresh_ = inbox;
  } else {
    sort_into_topics(inbox);
  }
  if (topics_hold_) topics_hold_ = std::any_of(open_.begin(), open_.end(), [](const Topic& t) { return !t.unread.empty(); });
  holding_ = !fresh_.empty() || topics_hold_;
}

void MailboxPort::sort_into_topics(const Inbox& inbox) {
  for (std::size_t k = 0; k < inbox.messages.size(); ++k)
    for (Topic& t : open_)
      if (t.id == inbox.messages[k].topic) {
        t.unread.add(inbox.messages[k], inbox.owners[k]);
        topics_hold_ = true;
        break;
      }
  // Messages on topics this agent has no receiver for reached it, and are not kept.
}

void MailboxPort::not_opened(std::uint32_t topic, const char* verb) {
  throw std::out_of_range(std::string("MailboxPort::") + verb + ": topic " + std::to_string(topic) + " was not opened");
}

void MailboxPort::check_types(std::uint32_t topic, std::uint64_t type_hash, std::span<const IncomingMessage> messages) const {
  for (const IncomingMessage& m : messages)
    if (m.type_hash != type_hash) {
      const Topic& t = open_[topic];
      throw std::runtime_error("topic '" + std::string(topics_->name(t.id)) + "': a message from '" + agents_->name(m.sender) +
                               "' has type '" + std::string(topics_->type_name(m.type_hash)) + "', but agent '" +
                               agents_->name(self_) + "' receives '" + t.type.name + "'");
    }
}

std::span<const IncomingMessage> MailboxPort::take(std::uint32_t topic) {
  check_opened(topic, "take");
  // Nothing unread nor taken on any topic (most agents, most steps): the topics are not even looked at.
  if (!holding_) return {};
  // Checked before anything is taken: a refused message leaves the topic as it was.
  if (topic == 0 && !fresh_.empty() && !fresh_taken_) {  // fresh_ is only ever for the first topic
    // The first take() since accept(), which left every topic's `taken` empty: the topic's
    // lists need no look.
    check_types(0, first_type_hash_, fresh_.messages);
    fresh_taken_ = true;
    return fresh_.messages;
  }
  if (!topics_hold_) return {};
  Topic& t = open_[topic];
  t.taken.clear();
  if (t.unread.empty()) return {};
  check_types(topic, t.type.hash, t.unread.messages());
  t.taken.swap(t.unread);
  holding_ = topics_hold_ = true;
  return t.taken.messages();
}

}  // namespace ascari
