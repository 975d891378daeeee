// The server as the gateway of inter-agent messages: after each step it takes every agent's
// outbox (in agent order, so the result is independent of threads and processes), updates
// the channel chain's filter from the states, passes each message and receiver through the
// stages, and schedules what survives; before each control step it hands out what is due.
// Each delivery carries what its receiver learns of the link (Reception): the sender's offset
// and the receiver's heading from the states the filter was updated from (those after the
// sending step's integration, step k + 1), the RSSI a stage set for that receiver.
// A real agent's message is offered to simulated agents only: real ones hear it straight from
// the sender, so they are neither receivers nor drops of it here.
#pragma once

#include "channel_chain.hpp"
#include "mailbox.hpp"
#include "state_database.hpp"
#include "worker_pool.hpp"

#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace ascari {

struct AgentMessageStats {
  std::uint64_t sent = 0;       // send calls
  std::uint64_t delivered = 0;  // (message, receiver) pairs delivered to this agent as sender
  std::uint64_t dropped = 0;    // (message, receiver) pairs dropped, of this agent's messages
  std::uint64_t received = 0;   // messages delivered to this agent
  std::uint64_t bytes_sent = 0;
  std::uint64_t bytes_received = 0;
};

struct StageStats {
  std::string plugin;
  std::string name;   // its `name` in the config; empty: none
  const std::string& label() const { return name.empty() ? plugin : name; }  // what traces and summaries call it
  std::string topic;  // the topic whose own chain it is in; empty in the default chain
  std::uint64_t dropped = 0;
  std::map<std::string, std::uint64_t, std::less<>> reasons;  // transparent: counted without a string per drop
};

struct MessageStats {
  std::uint64_t sent = 0;
  std::uint64_t delivered = 0;
  std::uint64_t dropped = 0;
  std::uint64_t in_flight = 0;  // scheduled, not yet due when the run ended
  std::uint64_t bytes_sent = 0;
  std::uint64_t bytes_delivered = 0;
  std::vector<AgentMessageStats> agents;
  std::vector<StageStats> stages;
  std::map<std::uint64_t, std::uint64_t> delay_steps;  // delivery delay in steps -> deliveries
  // What world plugins published (not in the counts above: they pass no channel).
  std::uint64_t world_sent = 0, world_delivered = 0;
};

// What happened to a message, for traces and observers. A message sent is one event; then
// one per receiver it was offered to: delivered (at the step it became readable) or dropped
// (by a stage, for a reason).
struct MessageEvent {
  enum class Kind : std::uint8_t { sent, delivered, dropped };
  Kind kind = Kind::sent;
  std::uint64_t message = 0;  // unique within the run, in sending order
  AgentId sender = 0;
  AgentId receiver = 0;       // the sender for `sent`
  std::string_view topic;     // valid for the whole run
  std::string_view type;      // the message's C++ type, valid for the whole run
  std::size_t bytes = 0;
  std::uint64_t sent_step = 0;
  std::uint64_t step = 0;     // when it happened: the sending step, or the step a delivery became readable
  int stage = -1;             // dropped: the stage's index in MessageStats::stages
  std::string_view reason;    // dropped: valid for the whole run
  // What the receiver learnt of the link (offset, RSSI, ...) when delivered; for a drop what it
  // would have (the offset from the routing step's states, the RSSI a stage had set, if any).
  Reception reception = {};
};

// A channel stage that failed during a run, named with its chain and the step.
class ChannelError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

class MessageRouter {
public:
  MessageRouter(const WorldConfig& world, const StateDatabase& database, const AgentDirectory& agents, const TopicDirectory& topics,
                ChannelChains chains);

  // After step k's control laws ran and the world was integrated: route every outbox. The
  // stages' rows (FilterModule::updateRows) and their verdicts on the messages of different
  // senders are spread over the threads of `spread` where the stages allow it; everything is
  // counted, traced and scheduled in sending order after, so the result does not depend on the
  // thread count.
  // `beside_commit`, when given, is handed to spread.after_beside() once the messages have been
  // through the stages, to run while they are counted and scheduled.
  void route(std::vector<Mailbox>& mailboxes, const StateDatabase& database, std::uint64_t sent_step, double sent_at,
             const WorkerPool::Spread& spread = WorkerPool::Spread::alone(), const std::function<void()>* beside_commit = nullptr);
  // Every agent as channels see them, at the database's step (for world plugins); valid until
  // the states change.
  AgentStates states_now(const StateDatabase& database, const WorkerPool::Spread& spread = WorkerPool::Spread::alone());
  // A world plugin's messages of step k (sender N + its index): to every agent, or those
  // named, readable at the next control step, past the channel chain.
  void publish(Outbox& outbox, AgentId sender, std::uint64_t sent_step, double sent_at);
  // Before the control laws of step k: fill the inboxes with what is due, and count the
  // deliveries in the statistics (and events). With Counting::later, count_deliveries()
  // counts them: it reads only what deliver() kept, so it may run beside the control laws;
  // the next route() or deliver() runs it if nobody did.
  enum class Counting { now, later };
  // With a pool, the inboxes are filled on its threads, receivers spread over them (the pool
  // must not be running a job already: deliver() is not one of its tasks).
  void deliver(std::vector<Mailbox>& mailboxes, std::uint64_t step, double time, Counting counting = Counting::now,
               WorkerPool* pool = nullptr);
  void count_deliveries();

  const MessageStats& stats() const { return stats_; }
  // When kept: the events since clear_events() (a step's deliveries, then what it sent and
  // dropped).
  // Kept while anyone asked for them (a trace, observers): each keep_events(true) holds until
  // a keep_events(false).
  void keep_events(bool keep) {
    event_keepers_ += keep ? 1 : (event_keepers_ > 0 ? -1 : 0);
    keep_events_ = event_keepers_ > 0;
  }
  void clear_events() { events_.clear(); }
  const std::vector<MessageEvent>& events() const { return events_; }
  // For the chain observers draw links from (WorldConfig::linked_chain()): the agents that sent
  // on its topics at the last route(), and whom each could reach as the stages' updateFilter()
  // left it (null without stages: everyone); only those senders' rows are filled in. Valid
  // until the next route().
  std::span<const AgentId> senders() const { return chains_[linked_].senders; }
  const FilterTable* filter() const {
    const Chain& c = chains_[linked_];
    return c.tables.empty() ? nullptr : &c.tables.back();
  }

private:
  struct Pending {
    AgentId receiver;
    std::shared_ptr<const SharedMessage> message;
    std::uint64_t id;     // MessageInfo::id
    Reception reception;  // the receiver's, measured when the message was routed
  };
  // A receiver on its way through the chain: what the stages said so far, beyond what they
  // said for the whole message in receive().
  struct Candidate {
    AgentId receiver;
    bool alive;
    double delay;
    double attenuation;  // dB
    double rssi;         // dBm, NaN until a stage sets it
    bool filtered = false;   // a directed message's receiver that a filter excluded
    std::uint32_t dropped_by = 0;  // when not alive: the stage
    std::string_view reason = {};
    // After the stages: what the receiver learns of the link, or would have (for a drop's
    // event; only when events are kept).
    Reception link = {};
    std::uint64_t due_in = 0;  // when alive: steps from sending to delivery (at least 1)
  };
  // How many receivers a stage dropped for one reason (the worker's kept copy of it, or the
  // router's own "filtered").
  struct DropCount {
    std::size_t stage;  // in MessageStats::stages
    std::string_view reason;
    std::uint64_t count;
  };


  // The deliveries scheduled for each step from the next one on. Emptied buckets keep their
  // capacity for later steps: scheduling allocates nothing in a steady state.
  class Schedule {
  public:
    // The deliveries due at `step` (after the last take_due()), to add to. Most of a step's
    // deliveries are due at one step: the bucket asked for last is at hand.
    std::vector<Pending>& at(std::uint64_t step);
    // Moves the deliveries due at `step` or before into `out` (emptied first), oldest step
    // first; a single due step's by swapping buffers, with no copy.
    void take_due(std::uint64_t step, std::vector<Pending>& out);

  private:
    std::uint64_t first_ = 0;  // the step of buckets_.front()
    std::deque<std::vector<Pending>> buckets_;
    std::vector<std::vector<Pending>> spare_;
    std::vector<Pending>* last_ = nullptr;  // the bucket at() returned last, until take_due()
    std::uint64_t last_step_ = 0;
  };

  // One COMMUNICATION chain with what the router keeps for it.
  struct Chain {
    ChannelChain stages;
    std::vector<FilterTable> tables;  // cumulative: what stages 0..k let through; each reads the rows its stage left from the one before
    std::vector<AgentId> senders;     // the step's, on this chain's topics
    std::size_t first_stage;          // where its stages are in MessageStats::stages
  };
  // What the stages made of one message, in sending order; its candidates are in the buffer
  // of the worker that evaluated it.
  struct Evaluation {
    OutgoingMessage* out = nullptr;
    AgentId sender = 0;
    Chain* chain = nullptr;
    std::uint64_t id = 0;
    std::uint64_t sequence = 0;  // MessageInfo::sequence
    std::string_view topic, type;
    unsigned worker = 0;
    std::uint32_t first = 0, count = 0;  // in scratch_[worker].candidates
    std::uint32_t dropped = 0;  // receivers the stages dropped
    std::string error;  // a stage failed: the ChannelError's text (nothing after it was evaluated)
  };

  // route() in three parts: takes the outboxes and updates the filters (false when nothing was
  // sent); passes the messages of the senders [begin, end) of sending_ through the stages, on
  // several threads at once (workers) when every stage in use says so (concurrent_); then
  // counts, traces and schedules everything in sending order.
  bool prepare_route(std::vector<Mailbox>& mailboxes, const StateDatabase& database, std::uint64_t sent_step, double sent_at,
                     const WorkerPool::Spread& spread);
  void evaluate(unsigned worker, std::size_t begin, std::size_t end);
  void commit_route(std::vector<Mailbox>& mailboxes);
  void update_filters(Chain& chain, const StateDatabase& database, const WorkerPool::Spread& spread);
  void fill_inboxes(std::vector<Mailbox>& mailboxes, double time, WorkerPool* pool);
  // The inboxes of the receivers [begin, end), from the messages order_ lays out.
  void fill_inboxes_of(std::vector<Mailbox>& mailboxes, AgentId begin, AgentId end, double time);
  // The stages' verdicts on one message, into `e` and `candidates`; throws what a stage threw,
  // with the stage in `stage`.
  void evaluate_one(Evaluation& e, std::vector<Candidate>& candidates, std::size_t& stage);
  std::string_view kept_reason(unsigned worker, std::string_view reason);
  // Counted while evaluating, on the threads; added into stats_ when committing.
  static void count_drops(Evaluation& e, std::span<const Candidate> candidates, std::vector<DropCount>& drops);
  void add_drops(std::span<const DropCount> drops);
  std::span<const Candidate> candidates_of(const Evaluation& e) const {
    return std::span<const Candidate>(scratch_[e.worker].candidates).subspan(e.first, e.count);
  }
  void commit_one(const Evaluation& e, std::span<const Candidate> candidates);
  void drop_event(const MessageInfo& message, const Candidate& c, std::size_t stage);
  std::string failure_text(std::size_t chain, std::size_t stage, std::uint64_t step, const char* what) const;
  Chain& chain_of(std::uint32_t topic);
  // A stage's exception as a ChannelError naming the stage and the step.
  [[noreturn]] void fail(const std::exception& e, std::uint64_t step) const;
  // The link from sender to receiver as the receiver learns it, from the routing step's states.
  Reception reception(AgentId sender, AgentId receiver, double rssi) const;
  // `out` as a message on its way (its bytes taken, not copied), in an object no receiver holds
  // any more, else a new one.
  std::shared_ptr<SharedMessage> store(OutgoingMessage& out, AgentId sender, std::uint64_t sent_step, double sent_at);
  std::string_view topic_name(std::uint32_t topic);
  std::string_view type_name(std::uint64_t hash);

  const WorldConfig* world_;
  const AgentDirectory* agents_;
  const TopicDirectory* topics_;
  std::vector<Chain> chains_;  // the default chain first, then the topics' own
  std::size_t linked_;         // the chain of WorldConfig::linked_chain()
  std::vector<std::uint32_t> chain_by_topic_;  // by topic id: the index in chains_, grown as topics appear
  std::pair<std::size_t, std::size_t> running_{};  // the chain and stage called last, for errors
  std::vector<AgentView> views_;
  // The views' x and y, and theta, packed: routing reads them for one receiver after another,
  // and these stay in the cache where the views do not.
  std::vector<Position> positions_;
  std::vector<double> headings_;
  std::vector<std::pair<std::size_t, std::size_t>> xy_;  // per agent: indices of its x and y states
  // Per agent: the index of its theta state (its state's size when absent), for headings_.
  std::vector<std::uint32_t> theta_;
  std::vector<std::uint8_t> real_;  // per agent: 1 for a real agent (SIMULATED: 0); empty when none is
  std::vector<AgentId> sending_;  // the step's senders, on any topic
  std::vector<Wall> walls_;  // the world's obstacles, edge by edge
  Schedule schedule_;
  // The messages of one delivery, receiver after receiver, each set in its place by whichever
  // thread fills that receiver's inbox. Its vectors only grow: what a step places is written
  // once, not first made empty on one thread.
  class DeliveryList {
  public:
    // Room for `count` messages, each place to be set with place(), which releases the owner it
    // held; the owners beyond are released now.
    void reset(std::size_t count);
    void place(std::size_t at, const IncomingMessage& message, MessageOwner owner) {
      messages_[at] = message;
      owners_[at] = std::move(owner);
    }
    std::span<const IncomingMessage> messages() const { return {messages_.data(), size_}; }
    std::span<const MessageOwner> owners() const { return {owners_.data(), size_}; }

  private:
    std::vector<IncomingMessage> messages_;
    std::vector<MessageOwner> owners_;
    std::size_t size_ = 0;
  };
  // The inboxes of the last two deliveries, agent after agent (a port sorts what it did not
  // take at the next step, so the older one must still be there then).
  DeliveryList inboxes_[2];
  int filling_ = 0;
  std::vector<Pending> due_;  // the last deliver()'s, until count_deliveries() has counted them
  // Per agent + 1: where its messages start in due order; once order_ is made, where they end.
  std::vector<std::uint32_t> first_due_;
  std::vector<std::uint32_t> order_;      // indices into due_, receiver after receiver
  // Per delivery in due_: its receiver and message, packed, which count_deliveries() reads
  // while the control laws run; the messages are the inboxes'.
  std::vector<AgentId> receiver_of_;
  std::vector<const SharedMessage*> message_of_;
  std::uint64_t delivered_step_ = 0;
  bool uncounted_ = false;  // the last deliver()'s deliveries are not in stats_ yet
  std::vector<AgentId> receivers_;        // whose inbox the last delivery set
  // What each worker writes while evaluating, a cache line of its own: workers writing
  // next to each other would slow each other down.
  struct alignas(64) WorkerScratch {
    std::vector<Candidate> candidates;
    std::deque<std::string> reasons;  // the drop reasons it met this step (a deque: they stay where they are)
    std::vector<DropCount> drops;     // this step's
  };
  std::vector<WorkerScratch> scratch_;  // per worker
  std::vector<Evaluation> evaluations_;             // the step's messages, in sending order
  std::vector<std::uint32_t> first_evaluation_;     // per entry of sending_ (and one past): its first message there
  std::uint64_t routing_step_ = 0;
  double routing_time_ = 0;
  bool concurrent_ = false;
  std::vector<std::shared_ptr<SharedMessage>> messages_;  // every message object, in use or not
  std::size_t reuse_from_ = 0;                             // where store() looks for a free object next
  std::vector<std::string_view> topic_names_;              // by topic id, from the directory
  std::vector<std::pair<std::uint64_t, std::string_view>> type_names_;
  std::uint64_t next_id_ = 0;
  MessageStats stats_;
  bool keep_events_ = false;
  int event_keepers_ = 0;
  std::vector<MessageEvent> events_;
};

}  // namespace ascari
