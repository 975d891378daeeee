// An agent's mail for one control step, and the MessagePort that transceivers use over it.
// The same classes serve agents hosted in the server and agents in their own process: only
// who fills the inbox and empties the outbox differs (the engine's router, or the frames).
#pragma once

#include <ascari/message_port.hpp>

#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

namespace ascari {

// The names of all agents by id, and ids by name: shared, read-only once built.
class AgentDirectory {
public:
  explicit AgentDirectory(std::vector<std::string> names);
  const std::string& name(std::uint32_t id) const { return names_[id]; }
  const std::uint32_t* find(std::string_view name) const;
  std::size_t size() const { return names_.size(); }
  const std::vector<std::string>& names() const { return names_; }

private:
  std::vector<std::string> names_;
  std::unordered_map<std::string, std::uint32_t> ids_;
};

// Topic names and message types by number, so that messages carry and compare numbers. Grows
// as agents open topics (at any time, from any thread); the numbers are local to a process
// (frames carry the names).
class TopicDirectory {
public:
  std::uint32_t intern(std::string_view topic);
  std::string_view name(std::uint32_t topic) const;
  void add_type(const TypeTag& type);
  // The name of a type added before, or "unknown type"; valid as long as the directory.
  std::string_view type_name(std::uint64_t hash) const;

private:
  mutable std::mutex mutex_;
  std::deque<std::string> names_;  // a deque: the names handed out stay where they are
  std::unordered_map<std::string_view, std::uint32_t> ids_;
  std::unordered_map<std::uint64_t, std::string> types_;
};

// A message on its way: stored once, shared by every receiver it is delivered to.
struct SharedMessage {
  std::uint32_t sender = 0;
  std::uint32_t topic = 0;  // in the process's TopicDirectory
  std::uint64_t type_hash = 0;
  double sent_at = 0;
  std::uint64_t sent_step = 0;
  std::vector<std::uint8_t> bytes;
};

using MessageOwner = std::shared_ptr<const SharedMessage>;

// The messages handed to an agent, as receivers read them, and what keeps each one alive.
class MessageList {
public:
  void add(const IncomingMessage& message, MessageOwner owner) {
    messages_.push_back(message);
    owners_.push_back(std::move(owner));
  }
  void clear() {
    messages_.clear();
    owners_.clear();
  }
  void swap(MessageList& other) noexcept {
    messages_.swap(other.messages_);
    owners_.swap(other.owners_);
  }
  bool empty() const { return messages_.empty(); }
  std::size_t size() const { return messages_.size(); }
  std::span<const IncomingMessage> messages() const { return messages_; }
  std::span<const MessageOwner> owners() const { return owners_; }

private:
  std::vector<IncomingMessage> messages_;
  std::vector<MessageOwner> owners_;
};

// How a receiver sees a message delivered at `delivered_at`, over a link it measured as
// `reception` (unknown by default).
IncomingMessage incoming(const SharedMessage& message, double delivered_at, const AgentDirectory& agents,
                         const Reception& reception = {});

// What an agent finds in its mailbox at a control step: a slice of a list its producer (the
// router, an agent process) keeps unchanged until it fills the mailbox twice more.
struct Inbox {
  std::span<const IncomingMessage> messages;
  std::span<const MessageOwner> owners;
  bool empty() const { return messages.empty(); }
};

// A message an agent sent during a control step.
struct OutgoingMessage {
  std::uint32_t topic = 0;  // in the process's TopicDirectory
  std::uint64_t type_hash = 0;
  bool broadcast = true;
  std::vector<std::uint32_t> to;  // agent ids, when not a broadcast
  std::vector<std::uint8_t> bytes;
};

// The messages of one control step. Cleared, its messages keep their buffers for the next
// step, so that sending allocates nothing once a run has warmed up.
class Outbox {
public:
  OutgoingMessage& add();
  void pop_back() { --size_; }
  void clear() { size_ = 0; }
  bool empty() const { return size_ == 0; }
  std::size_t size() const { return size_; }
  OutgoingMessage* begin() { return messages_.data(); }
  OutgoingMessage* end() { return messages_.data() + size_; }
  const OutgoingMessage* begin() const { return messages_.data(); }
  const OutgoingMessage* end() const { return messages_.data() + size_; }

private:
  std::vector<OutgoingMessage> messages_;
  std::size_t size_ = 0;
};

struct Mailbox {
  Inbox inbox;    // due at this control step, set before the control law runs
  Outbox outbox;  // sent during this control step
};

// Fills one agent's inbox step after step (an agent process, tests): two lists in turn, so
// that what the port was handed at the last step is still there when it sorts it.
class InboxFiller {
public:
  void add(MessageOwner message, double delivered_at, const AgentDirectory& agents, const Reception& reception = {});
  // The mailbox's inbox becomes what was added since the last hand_over().
  void hand_over(Mailbox& mailbox);

private:
  void start_filling();
  MessageList lists_[2];
  int filling_ = 0;
  bool started_ = false;
};

// Aligned to a cache line, what accept() and take() read at every step first: with 10,000
// agents each line of an agent's objects is a cache miss at each step.
class alignas(64) MailboxPort final : public MessagePort {
public:
  MailboxPort(const AgentDirectory& agents, TopicDirectory& topics, std::uint32_t self, Mailbox& mailbox);

  // At the start of a control step: the mailbox's inbox becomes readable (and the messages
  // taken at the previous step are released).
  void accept();
  // Whether the last inbox is still to be sorted into its topics (a law that did not take all
  // of it): accept() must then run before its producer fills the mailbox twice more, although
  // nothing new came.
  bool holds_untaken_inbox() const { return !fresh_.empty() && !fresh_taken_; }

  std::uint32_t open_topic(std::string_view topic, const TypeTag& type) override;
  void send(std::uint32_t topic, std::span<const std::string> to, std::span<const std::uint8_t> bytes) override;
  std::span<const IncomingMessage> take(std::uint32_t topic) override;

private:
  struct Topic {
    std::uint32_t id;  // in the TopicDirectory
    TypeTag type;
    MessageList unread;
    MessageList taken;  // returned by the last take(), alive until the next take() or accept()
  };
  void sort_into_topics(const Inbox& inbox);
  // At every send() and take(): inline, the throw apart. The first topic without a look at open_.
  void check_opened(std::uint32_t topic, const char* verb) const {
    if (topic == 0 ? opened_ == 0 : topic >= open_.size()) [[unlikely]]
      not_opened(topic, verb);
  }
  [[noreturn]] static void not_opened(std::uint32_t topic, const char* verb);
  void check_types(std::uint32_t topic, std::uint64_t type_hash, std::span<const IncomingMessage> messages) const;

  // What the usual step reads (an agent with one topic: accept(), take() of all its mail, a
  // send()), in the first line; open_ and the rest after it.
  Mailbox* mailbox_;
  bool holding_ = false;      // fresh_, or some topic's unread or taken, is not empty
  bool topics_hold_ = false;  // some topic's unread or taken may not be empty
  bool fresh_taken_ = false;
  std::uint8_t opened_ = 0;  // open_.size(), up to 2 (more than one topic)
  // The first topic's, as in open_[0], here too: the usual delivery (every message for an
  // agent's only topic) is checked without a look at open_.
  std::uint32_t first_topic_ = 0;
  std::uint64_t first_type_hash_ = 0;
  // The last inbox, when all of it is for the only open topic and nothing older is unread:
  // take() then hands it out as it is, with no copy.
  Inbox fresh_;
  std::vector<Topic> open_;  // by the number open_topic() returned
  const AgentDirectory* agents_;
  TopicDirectory* topics_;
  std::uint32_t self_;
};

}  // namespace ascari
