#include "message_router.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>

namespace ascari {

namespace {
std::size_t state_index(const std::vector<std::string>& names, const char* name) {
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? names.size() : static_cast<std::size_t>(it - names.begin());
}

constexpr double nan = std::numeric_limits<double>::quiet_NaN();
}  // namespace

MessageRouter::MessageRouter(const WorldConfig& world, const StateDatabase& database, const AgentDirectory& agents,
                             const TopicDirectory& topics, ChannelChains chains)
    : world_(&world), agents_(&agents), topics_(&topics), linked_(world.linked_chain_index()), views_(database.size()),
      positions_(database.size()), headings_(database.size()) {
  stats_.agents.resize(database.size());
  for (ChannelChain& c : chains.all()) {
    const std::size_t stages = c.size();
    chains_.push_back({std::move(c), std::vector<FilterTable>(stages), {}, stats_.stages.size()});
    const ChannelChain& chain = chains_.back().stages;
    for (std::size_t k = 0; k < stages; ++k)
      stats_.stages.push_back({chain.plugin(k), chain.name(k) == chain.plugin(k) ? std::string() : chain.name(k), chain.topic(), 0, {}});
  }
  for (const Obstacle& o : world.obstacles) {
    const std::size_t n = o.points.size();
    for (std::size_t k = 0; k + 1 < n + (o.closed ? 1 : 0); ++k) {
      const auto& a = o.points[k];
      const auto& b = o.points[(k + 1) % n];
      walls_.push_back({a.x, a.y, b.x, b.y});
    }
  }
  for (std::size_t i = 0; i < database.size(); ++i) {
    AgentView& v = views_[i];
    v.name = &database.agent(i).name;
    v.state_names = &database.state_names(i);
    v.radius = database.agent(i).area.radius;
    v.parameters = &database.agent(i).parameters;
    xy_.emplace_back(state_index(*v.state_names, "x"), state_index(*v.state_names, "y"));
    theta_.push_back(static_cast<std::uint32_t>(state_index(*v.state_names, "theta")));
    if (!database.agent(i).simulated) {
      if (real_.empty()) real_.assign(database.size(), 0);
      real_[i] = 1;
    }
  }
}

AgentStates MessageRouter::states_now(const StateDatabase& database, const WorkerPool::Spread& spread) {
  spread(views_.size(), [&](unsigned, std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      AgentView& v = views_[i];
      v.state = database.state(i);
      const auto [x, y] = xy_[i];
      v.x = x < v.state.size() ? v.state[x] : std::nan("");
      v.y = y < v.state.size() ? v.state[y] : std::nan("");
      positions_[i] = {v.x, v.y};
      headings_[i] = theta_[i] < v.state.size() ? v.state[theta_[i]] : Reception::unknown;
    }
  });
  return {database.time(), database.step(), views_, {}, walls_, 1, positions_};
}

void MessageRouter::update_filters(Chain& chain, const StateDatabase& database, const WorkerPool::Spread& spread) {
  AgentStates states = states_now(database, spread);
  states.senders = chain.senders;
  states.workers = spread.workers();
  for (std::size_t k = 0; k < chain.stages.size(); ++k) {
    FilterTable& table = chain.tables[k];
    if (k == 0) {
      table.reset(views_.size());
    } else {
      table.start_from(chain.tables[k - 1]);
    }
    running_.second = k;
    FilterModule& stage = chain.stages.stage(k);
    stage.updateFilter(states, table);
    if (!stage.rows_per_sender()) continue;
    table.share_rows();
    // Even when a stage throws: the table must know every row it holds at its next reset.
    struct EndSharing {
      FilterTable& table;
      std::span<const AgentId> senders;
      ~EndSharing() { table.end_sharing(senders); }
    } end_sharing{table, states.senders};
    spread(states.senders.size(), [&](unsigned worker, std::size_t begin, std::size_t end) {
      stage.updateRows(states, states.senders.subspan(begin, end - begin), worker, table);
    });
  }
}

MessageRouter::Chain& MessageRouter::chain_of(std::uint32_t topic) {
  while (chain_by_topic_.size() <= topic) {
    const std::string_view name = topic_name(static_cast<std::uint32_t>(chain_by_topic_.size()));
    std::uint32_t index = 0;
    for (std::uint32_t c = 1; c < chains_.size() && index == 0; ++c)
      if (chains_[c].stages.topic() == name) index = c;
    chain_by_topic_.push_back(index);
  }
  return chains_[chain_by_topic_[topic]];
}

std::string MessageRouter::failure_text(std::size_t c, std::size_t k, std::uint64_t step, const char* what) const {
  const ChannelChain& chain = chains_[c].stages;
  return "channel '" + chain.name(k) + "' (stage " + std::to_string(k + 1) + " of " + chain.label() + ") failed at step " +
         std::to_string(step) + ": " + what;
}

void MessageRouter::fail(const std::exception& e, std::uint64_t step) const {
  throw ChannelError(failure_text(running_.first, running_.second, step, e.what()));
}

std::vector<MessageRouter::Pending>& MessageRouter::Schedule::at(std::uint64_t step) {
  if (last_ && step == last_step_) return *last_;
  if (buckets_.empty()) first_ = step;
  while (step < first_) {
    buckets_.emplace_front();
    --first_;
  }
  while (step - first_ >= buckets_.size()) {
    buckets_.emplace_back();
    if (!spare_.empty()) {
      buckets_.back().swap(spare_.back());
      spare_.pop_back();
    }
  }
  // Growing a deque at either end leaves its elements where they are: the bucket stays valid
  // until take_due() removes it.
  last_step_ = step;
  last_ = &buckets_[step - first_];
  return *last_;
}

void MessageRouter::Schedule::take_due(std::uint64_t step, std::vector<Pending>& out) {
  out.clear();
  last_ = nullptr;
  while (!buckets_.empty() && first_ <= step) {
    std::vector<Pending>& bucket = buckets_.front();
    if (out.empty()) {
      out.swap(bucket);  // the usual case, one step due: its bucket as it is
    } else {
      out.insert(out.end(), std::make_move_iterator(bucket.begin()), std::make_move_iterator(bucket.end()));
      bucket.clear();
    }
    spare_.push_back(std::move(bucket));
    buckets_.pop_front();
    ++first_;
  }
}

std::shared_ptr<SharedMessage> MessageRouter::store(OutgoingMessage& out, AgentId sender, std::uint64_t sent_step, double sent_at) {
  const std::shared_ptr<SharedMessage> stored = [&] {
    // Messages are released in about the order they were sent, so the oldest objects are
    // looked at first; a few looks bound the cost when many are still in flight.
    for (int look = 0; look < 4 && !messages_.empty(); ++look) {
      if (reuse_from_ >= messages_.size()) reuse_from_ = 0;
      std::shared_ptr<SharedMessage>& m = messages_[reuse_from_++];
      // Only the router is running here, and only it holds a free object.
      if (m.use_count() == 1) return m;
    }
    return messages_.emplace_back(std::make_shared<SharedMessage>());
  }();
  stored->sender = sender;
  stored->topic = out.topic;
  stored->type_hash = out.type_hash;
  stored->sent_at = sent_at;
  stored->sent_step = sent_step;
  stored->bytes.swap(out.bytes);  // both keep a buffer with capacity
  return stored;
}

std::string_view MessageRouter::topic_name(std::uint32_t topic) {
  while (topic_names_.size() <= topic) topic_names_.emplace_back(topics_->name(static_cast<std::uint32_t>(topic_names_.size())));
  return topic_names_[topic];
}

std::string_view MessageRouter::type_name(std::uint64_t hash) {
  for (const auto& [h, name] : type_names_)
    if (h == hash) return name;
  return type_names_.emplace_back(hash, topics_->type_name(hash)).second;
}

void MessageRouter::count_drops(Evaluation& e, std::span<const Candidate> candidates, std::vector<DropCount>& drops) {
  const std::size_t first_stage = e.chain->first_stage;
  e.dropped = 0;
  for (const Candidate& c : candidates) {
    if (c.alive) continue;
    ++e.dropped;
    const std::size_t stage = first_stage + c.dropped_by;
    // A worker keeps one copy of each reason: its views compare by address.
    auto known = std::find_if(drops.begin(), drops.end(),
                              [&](const DropCount& d) { return d.stage == stage && d.reason.data() == c.reason.data(); });
    if (known == drops.end()) known = drops.insert(drops.end(), {stage, c.reason, 0});
    ++known->count;
  }
}

void MessageRouter::add_drops(std::span<const DropCount> drops) {
  for (const DropCount& d : drops) {
    stats_.dropped += d.count;
    StageStats& stage = stats_.stages[d.stage];
    stage.dropped += d.count;
    auto known = stage.reasons.find(d.reason);
    if (known == stage.reasons.end()) known = stage.reasons.emplace(std::string(d.reason), 0).first;
    known->second += d.count;
  }
}

void MessageRouter::drop_event(const MessageInfo& message, const Candidate& c, std::size_t stage) {
  const auto& reasons = stats_.stages[stage].reasons;
  events_.push_back({MessageEvent::Kind::dropped, message.id, message.sender, c.receiver, message.topic, message.type_name,
                     message.bytes.size(), message.sent_step, message.sent_step, static_cast<int>(stage),
                     reasons.find(c.reason)->first, c.link});
}

Reception MessageRouter::reception(AgentId sender, AgentId receiver, double rssi) const {
  const Position &s = positions_[sender], &r = positions_[receiver];
  return {s.x - r.x, s.y - r.y, headings_[receiver], rssi};
}

void MessageRouter::route(std::vector<Mailbox>& mailboxes, const StateDatabase& database, std::uint64_t sent_step,
                          double sent_at, const WorkerPool::Spread& spread, const std::function<void()>* beside_commit) {
  count_deliveries();
  const bool sent = prepare_route(mailboxes, database, sent_step, sent_at, spread);
  if (sent && concurrent_) {
    spread(sending_.size(), [this](unsigned worker, std::size_t begin, std::size_t end) { evaluate(worker, begin, end); });
  } else if (sent) {
    evaluate(0, 0, sending_.size());
  }
  if (beside_commit) spread.after_beside(*beside_commit);
  if (sent) commit_route(mailboxes);
}

bool MessageRouter::prepare_route(std::vector<Mailbox>& mailboxes, const StateDatabase& database, std::uint64_t sent_step,
                                  double sent_at, const WorkerPool::Spread& spread) {
  routing_step_ = sent_step;
  routing_time_ = sent_at;
  evaluations_.clear();
  first_evaluation_.clear();
  sending_.clear();
  try {
    for (std::size_t c = 0; c < chains_.size(); ++c) {
      running_ = {c, 0};
      chains_[c].senders.clear();
      chains_[c].stages.apply_changes(sent_at);
    }
    for (std::size_t i = 0; i < mailboxes.size(); ++i) {
      if (mailboxes[i].outbox.empty()) continue;
      const auto sender = static_cast<AgentId>(i);
      sending_.push_back(sender);
      first_evaluation_.push_back(static_cast<std::uint32_t>(evaluations_.size()));
      std::uint64_t sequence = stats_.agents[sender].sent;
      for (OutgoingMessage& message : mailboxes[i].outbox) {
        Chain& chain = chain_of(message.topic);
        if (chain.senders.empty() || chain.senders.back() != sender) chain.senders.push_back(sender);
        Evaluation& e = evaluations_.emplace_back();
        e.out = &message;
        e.sender = sender;
        e.chain = &chain;
        e.id = next_id_++;
        e.sequence = sequence++;
        e.topic = topic_name(message.topic);
        e.type = type_name(message.type_hash);
      }
    }
    first_evaluation_.push_back(static_cast<std::uint32_t>(evaluations_.size()));
    if (sending_.empty()) return false;
    concurrent_ = true;
    for (std::size_t c = 0; c < chains_.size(); ++c) {
      running_.first = c;
      if (chains_[c].senders.empty()) continue;
      update_filters(chains_[c], database, spread);
      concurrent_ = concurrent_ && chains_[c].stages.concurrent_senders();
    }
  } catch (const std::exception& e) {
    fail(e, sent_step);
  }
  scratch_.resize(std::max<std::size_t>(scratch_.size(), spread.workers()));
  for (WorkerScratch& w : scratch_) {
    w.candidates.clear();
    w.drops.clear();
    w.reasons.clear();  // the last step's were copied when it was committed
  }
  return true;
}

void MessageRouter::evaluate(unsigned worker, std::size_t begin, std::size_t end) {
  std::vector<Candidate>& candidates = scratch_[worker].candidates;
  for (std::size_t m = first_evaluation_[begin]; m < first_evaluation_[end]; ++m) {
    Evaluation& e = evaluations_[m];
    e.worker = worker;
    e.first = static_cast<std::uint32_t>(candidates.size());
    std::size_t stage = 0;
    try {
      evaluate_one(e, candidates, stage);
    } catch (const std::exception& x) {
      // Recorded, not thrown: commit_route() counts what came before it, then reports it.
      e.error = failure_text(static_cast<std::size_t>(e.chain - chains_.data()), stage, routing_step_, x.what());
      return;
    }
    e.count = static_cast<std::uint32_t>(candidates.size() - e.first);
    count_drops(e, candidates_of(e), scratch_[worker].drops);
  }
}

std::string_view MessageRouter::kept_reason(unsigned worker, std::string_view reason) {
  // A stage's reason need only be valid while it is called: kept here until the step is
  // committed, once per worker and text.
  std::deque<std::string>& kept = scratch_[worker].reasons;
  for (const std::string& r : kept)
    if (r == reason) return r;
  return kept.emplace_back(reason);
}

void MessageRouter::evaluate_one(Evaluation& e, std::vector<Candidate>& candidates, std::size_t& k) {
  const OutgoingMessage& out = *e.out;
  Chain& chain = *e.chain;
  ChannelChain& stages = chain.stages;
  const AgentId sender = e.sender;
  const MessageInfo info{e.id, sender, out.broadcast, e.topic, e.type, out.bytes, routing_time_, routing_step_, e.sequence};
  const std::size_t first = candidates.size();
  const std::size_t n = views_.size();
  const bool from_real = !real_.empty() && real_[sender];

  // Who is asked: a broadcast reaches whom the whole filter lets hear the sender (the others
  // are not drops); a directed message to an agent the filter excludes is a drop by the stage
  // that excluded it.
  if (out.broadcast) {
    if (stages.size() == 0 || chain.tables.back().hears_everyone(sender)) {
      for (AgentId r = 0; r < n; ++r)
        if (r != sender && !(from_real && real_[r])) candidates.push_back({r, true, 0.0, 0.0, nan});
    } else {
      for (AgentId r : chain.tables.back().receivers(sender))
        if (r != sender && !(from_real && real_[r])) candidates.push_back({r, true, 0.0, 0.0, nan});
    }
  } else {
    for (AgentId r : out.to) {
      if (r >= n) continue;  // to a world plugin: it hears every message on its topics anyway
      if (from_real && real_[r]) continue;
      std::size_t excluded_by = stages.size();
      for (std::size_t s = 0; s < stages.size() && excluded_by == stages.size(); ++s)
        if (!chain.tables[s].allows(sender, r)) excluded_by = s;
      if (excluded_by < stages.size()) {
        candidates.push_back({r, false, 0.0, 0.0, nan, true, static_cast<std::uint32_t>(excluded_by), "filtered"});
      } else {
        candidates.push_back({r, true, 0.0, 0.0, nan});
      }
    }
  }
  const std::span<Candidate> mine = std::span(candidates).subspan(first);
  const auto drop_at = [&](Candidate& c, std::size_t stage, std::string_view reason, double rssi) {
    c.alive = false;
    c.dropped_by = static_cast<std::uint32_t>(stage);
    c.reason = kept_reason(e.worker, reason);
    c.rssi = rssi;
  };

  // Every stage sees the message enter, even when nobody is left to hear it (a sender still
  // transmits); Verdict::delay() and attenuation() are always what accumulated so far along
  // the chain, for the whole message in receive() and for the receiver in forward().
  Verdict verdict;
  double message_delay = 0, message_attenuation = 0;
  for (k = 0; k < stages.size(); ++k) {
    verdict.reset(message_delay, message_attenuation);
    stages.stage(k).receive(info, verdict);
    if (verdict.dropped()) {  // the whole message, for every receiver left: no receiver's RSSI goes with it
      for (Candidate& c : mine)
        if (c.alive) drop_at(c, k, verdict.reason(), Reception::unknown);
      break;
    }
    message_delay = verdict.delay();
    message_attenuation = verdict.attenuation();
    if (!std::isnan(verdict.rssi()))  // an RSSI for the whole message: every receiver's
      for (Candidate& c : mine) c.rssi = verdict.rssi();
    for (Candidate& c : mine) {
      if (!c.alive) continue;
      verdict.reset(message_delay + c.delay, message_attenuation + c.attenuation, c.rssi);
      stages.stage(k).forward(info, c.receiver, verdict);
      if (verdict.dropped()) {
        drop_at(c, k, verdict.reason(), verdict.rssi());
      } else {
        c.delay = verdict.delay() - message_delay;
        c.attenuation = verdict.attenuation() - message_attenuation;
        c.rssi = verdict.rssi();
      }
    }
  }
  // Here rather than when committing: the receivers' states are read on every thread. A
  // receiver the filter excluded never had a link, whatever RSSI the whole message carried.
  const double dt = world_->time_step;
  for (Candidate& c : mine) {
    if (c.alive || keep_events_) c.link = reception(sender, c.receiver, c.filtered ? Reception::unknown : c.rssi);
    if (c.alive)
      c.due_in = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(std::max(0.0, c.delay + message_delay) / dt)));
  }
}

void MessageRouter::commit_route(std::vector<Mailbox>& mailboxes) {
  const auto failed = std::find_if(evaluations_.begin(), evaluations_.end(), [](const Evaluation& e) { return !e.error.empty(); });
  if (failed != evaluations_.end()) {
    // Other threads went on after it: only what came before it counts, as on one thread.
    for (WorkerScratch& w : scratch_) w.drops.clear();
    for (auto e = evaluations_.begin(); e != failed; ++e) count_drops(*e, candidates_of(*e), scratch_[0].drops);
  }
  // Before committing: a drop's event names its reason's entry in the statistics.
  for (const WorkerScratch& w : scratch_) add_drops(w.drops);
  for (auto e = evaluations_.begin(); e != failed; ++e) commit_one(*e, candidates_of(*e));
  if (failed != evaluations_.end()) throw ChannelError(failed->error);
  for (AgentId i : sending_) mailboxes[i].outbox.clear();
}

// In the order the serial chain met them: the sent event, the filter's drops, each stage's drops
// receiver after receiver, then the deliveries scheduled.
void MessageRouter::commit_one(const Evaluation& e, std::span<const Candidate> candidates) {
  OutgoingMessage& out = *e.out;
  const AgentId sender = e.sender;
  ++stats_.sent;
  stats_.agents[sender].sent += 1;
  stats_.agents[sender].bytes_sent += out.bytes.size();
  stats_.bytes_sent += out.bytes.size();
  const std::shared_ptr<SharedMessage> stored = store(out, sender, routing_step_, routing_time_);
  const MessageInfo info{e.id, sender, out.broadcast, e.topic, e.type, stored->bytes, routing_time_, routing_step_, e.sequence};
  if (keep_events_)
    events_.push_back({MessageEvent::Kind::sent, info.id, sender, sender, info.topic, info.type_name, info.bytes.size(), routing_step_,
                       routing_step_, -1, {}, {}});
  stats_.agents[sender].dropped += e.dropped;
  if (keep_events_) {
    const Chain& chain = *e.chain;
    for (const Candidate& c : candidates)
      if (c.filtered) drop_event(info, c, chain.first_stage + c.dropped_by);
    for (std::size_t k = 0; k < chain.stages.size(); ++k)
      for (const Candidate& c : candidates)
        if (!c.alive && !c.filtered && c.dropped_by == k) drop_event(info, c, chain.first_stage + k);
  }
  // The step's list asked for once per run of receivers due together (usually all of them).
  std::vector<Pending>* due = nullptr;
  std::uint64_t due_in = 0;
  for (const Candidate& c : candidates) {
    if (!c.alive) continue;
    if (!due || c.due_in != due_in) {
      due = &schedule_.at(routing_step_ + c.due_in);
      due_in = c.due_in;
    }
    due->emplace_back(c.receiver, stored, info.id, c.link);
  }
  stats_.in_flight += candidates.size() - e.dropped;
}

void MessageRouter::publish(Outbox& outbox, AgentId sender, std::uint64_t sent_step, double sent_at) {
  const std::size_t n = views_.size();
  for (OutgoingMessage& out : outbox) {
    ++stats_.world_sent;
    const std::shared_ptr<SharedMessage> stored = store(out, sender, sent_step, sent_at);
    const auto deliver_to = [&](AgentId r) { schedule_.at(sent_step + 1).emplace_back(r, stored, 0, Reception{}); };
    if (out.broadcast) {
      for (AgentId r = 0; r < n; ++r) deliver_to(r);
    } else {
      for (AgentId r : out.to)
        if (r < n) deliver_to(r);
    }
  }
  outbox.clear();
}

// deliver() visits receivers, their mailboxes and their statistics in an order the cache
// cannot guess: each is asked for this many messages before it is needed, so that with
// thousands of agents the misses overlap instead of following one another.
constexpr std::size_t deliver_ahead = 8;

void MessageRouter::DeliveryList::reset(std::size_t count) {
  // The owners in the places to be filled are released by place(), on the filling threads.
  for (std::size_t k = count; k < size_; ++k) owners_[k].reset();
  if (messages_.size() < count) {
    messages_.resize(count);
    owners_.resize(count);
  }
  size_ = count;
}

void MessageRouter::deliver(std::vector<Mailbox>& mailboxes, std::uint64_t step, double time, Counting counting, WorkerPool* pool) {
  count_deliveries();
  for (std::size_t k = 0; k < receivers_.size(); ++k) {
    if (k + deliver_ahead < receivers_.size()) __builtin_prefetch(&mailboxes[receivers_[k + deliver_ahead]], 1);
    mailboxes[receivers_[k]].inbox = {};
  }
  receivers_.clear();
  schedule_.take_due(step, due_);
  filling_ ^= 1;
  if (due_.empty()) {
    inboxes_[filling_].reset(0);
    return;
  }
  first_due_.assign(mailboxes.size() + 1, 0);
  receiver_of_.resize(due_.size());
  message_of_.resize(due_.size());
  for (std::size_t k = 0; k < due_.size(); ++k) {
    receiver_of_[k] = due_[k].receiver;
    message_of_[k] = due_[k].message.get();
    if (first_due_[receiver_of_[k] + 1]++ == 0) receivers_.push_back(receiver_of_[k]);
  }
  fill_inboxes(mailboxes, time, pool);
  delivered_step_ = step;
  uncounted_ = true;
  if (counting == Counting::now) count_deliveries();
}

void MessageRouter::count_deliveries() {
  if (!uncounted_) return;
  uncounted_ = false;
  const std::uint64_t step = delivered_step_;
  // Counted per run of equal delays (most messages due at a step were sent together): one
  // look-up in the map per run instead of one per message.
  std::uint64_t delay = 0, same_delay = 0;
  for (std::size_t k = 0; k < due_.size(); ++k) {
    if (k + deliver_ahead < due_.size()) {
      __builtin_prefetch(&stats_.agents[receiver_of_[k + deliver_ahead]], 1);
      __builtin_prefetch(message_of_[k + deliver_ahead]);
    }
    const AgentId receiver = receiver_of_[k];
    const SharedMessage& m = *message_of_[k];
    if (m.sender >= views_.size()) {
      ++stats_.world_delivered;
      continue;
    }
    --stats_.in_flight;
    ++stats_.delivered;
    stats_.bytes_delivered += m.bytes.size();
    stats_.agents[m.sender].delivered += 1;
    stats_.agents[receiver].received += 1;
    stats_.agents[receiver].bytes_received += m.bytes.size();
    if (step - m.sent_step != delay && same_delay > 0) {
      stats_.delay_steps[delay] += same_delay;
      same_delay = 0;
    }
    delay = step - m.sent_step;
    ++same_delay;
    if (keep_events_)
      events_.push_back({MessageEvent::Kind::delivered, due_[k].id, m.sender, receiver, topic_name(m.topic), type_name(m.type_hash),
                         m.bytes.size(), m.sent_step, step, -1, {}, due_[k].reception});
  }
  if (same_delay > 0) stats_.delay_steps[delay] += same_delay;
  // Released now, while their lines are at hand (their messages' owners were moved into the
  // inboxes): at the next step's take_due() each would be a cache miss on the serial path.
  due_.clear();
}

// Below this many messages, filling them is shorter than handing half of them to another thread
// (1,024 take about 35 µs on one thread at 10,000 agents).
constexpr std::size_t fill_on_threads_from = 1024;

void MessageRouter::fill_inboxes(std::vector<Mailbox>& mailboxes, double time, WorkerPool* pool) {
  // Laid out receiver after receiver (a counting sort, stable: each receiver's messages keep
  // their order), so that the control pass reads them in the order it visits the agents.
  // The running sum in a local: the stores to the counts could alias it.
  std::uint32_t before = 0;
  for (std::size_t a = 1; a <= mailboxes.size(); ++a) first_due_[a] = before += first_due_[a];
  order_.resize(due_.size());
  for (std::uint32_t k = 0; k < due_.size(); ++k) order_[first_due_[receiver_of_[k]]++] = k;
  // Room for all first: the mailboxes are handed slices of the list as it fills.
  inboxes_[filling_].reset(order_.size());
  const auto agents = static_cast<AgentId>(mailboxes.size());
  if (!pool || pool->size() == 1 || order_.size() < fill_on_threads_from) {
    fill_inboxes_of(mailboxes, 0, agents, time);
    return;
  }
  pool->run(agents, [&](unsigned, std::size_t begin, std::size_t end) {
    fill_inboxes_of(mailboxes, static_cast<AgentId>(begin), static_cast<AgentId>(end), time);
  });
}

void MessageRouter::fill_inboxes_of(std::vector<Mailbox>& mailboxes, AgentId begin, AgentId end, double time) {
  const std::size_t from = begin == 0 ? 0 : first_due_[begin - 1], to = first_due_[end - 1];
  DeliveryList& list = inboxes_[filling_];
  const std::span<const IncomingMessage> messages = list.messages();
  const std::span<const MessageOwner> owners = list.owners();
  std::size_t first = from;  // the current receiver's first message
  for (std::size_t j = from; j < to; ++j) {
    if (j + deliver_ahead < to) {
      const std::uint32_t ahead = order_[j + deliver_ahead];
      __builtin_prefetch(&agents_->name(message_of_[ahead]->sender));  // short names are in the string itself
      __builtin_prefetch(&mailboxes[receiver_of_[ahead]], 1);  // written below once its messages are all in the list
    }
    const std::uint32_t k = order_[j];
    const AgentId receiver = receiver_of_[k];
    list.place(j, incoming(*message_of_[k], time, *agents_, due_[k].reception), std::move(due_[k].message));
    if (j + 1 < to && receiver_of_[order_[j + 1]] == receiver) continue;
    mailboxes[receiver].inbox = {messages.subspan(first, j + 1 - first), owners.subspan(first, j + 1 - first)};
    first = j + 1;
  }
}

}  // namespace ascari
