#include "message_router.hpp"

#include <algorithm>
#include <cmath>

namespace ascari {

namespace {
std::size_t state_index(const std::vector<std::string>& names, const char* name) {
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? names.size() : static_cast<std::size_t>(it - names.begin());
}
}  // namespace

MessageRouter::MessageRouter(const WorldConfig& world, const StateDatabase& database, ChannelChain chain)
    : world_(&world), chain_(std::move(chain)), views_(database.size()), tables_(chain_.size()) {
  stats_.agents.resize(database.size());
  for (std::size_t k = 0; k < chain_.size(); ++k) stats_.stages.push_back({chain_.name(k), 0, {}});
  for (std::size_t i = 0; i < database.size(); ++i) {
    AgentView& v = views_[i];
    v.name = &database.agent(i).name;
    v.state_names = &database.state_names(i);
    v.radius = database.agent(i).area.radius;
    v.parameters = &database.agent(i).parameters;
    xy_.emplace_back(state_index(*v.state_names, "x"), state_index(*v.state_names, "y"));
  }
}

void MessageRouter::update_filters(const StateDatabase& database) {
  for (std::size_t i = 0; i < views_.size(); ++i) {
    AgentView& v = views_[i];
    v.state = database.state(i);
    const auto [x, y] = xy_[i];
    v.x = x < v.state.size() ? v.state[x] : std::nan("");
    v.y = y < v.state.size() ? v.state[y] : std::nan("");
  }
  const AgentStates states{database.time(), database.step(), views_, senders_};
  for (std::size_t k = 0; k < chain_.size(); ++k) {
    if (k == 0) {
      tables_[0].reset(views_.size());
    } else {
      tables_[k] = tables_[k - 1];
    }
    chain_.stage(k).updateFilter(states, tables_[k]);
  }
}

void MessageRouter::drop(AgentId sender, std::size_t stage, std::string_view reason, std::uint64_t pairs) {
  stats_.dropped += pairs;
  stats_.agents[sender].dropped += pairs;
  stats_.stages[stage].dropped += pairs;
  auto& reasons = stats_.stages[stage].reasons;
  const auto known = reasons.find(reason);
  (known != reasons.end() ? known->second : reasons[std::string(reason)]) += pairs;
}

void MessageRouter::route(std::vector<Mailbox>& mailboxes, const StateDatabase& database, std::uint64_t sent_step,
                          double sent_at) {
  senders_.clear();
  for (std::size_t i = 0; i < mailboxes.size(); ++i)
    if (!mailboxes[i].outbox.empty()) senders_.push_back(static_cast<AgentId>(i));
  if (senders_.empty()) return;
  update_filters(database);
  for (std::size_t i = 0; i < mailboxes.size(); ++i) {
    for (wire::Outgoing& message : mailboxes[i].outbox) route_one(message, static_cast<AgentId>(i), sent_step, sent_at);
    mailboxes[i].outbox.clear();
  }
}

void MessageRouter::route_one(wire::Outgoing& out, AgentId sender, std::uint64_t sent_step, double sent_at) {
  ++stats_.sent;
  stats_.agents[sender].sent += 1;
  stats_.agents[sender].bytes_sent += out.bytes.size();
  stats_.bytes_sent += out.bytes.size();
  const auto stored = std::make_shared<SharedMessage>(
      SharedMessage{sender, std::move(out.topic), out.type_hash, std::move(out.type_name), sent_at, sent_step, std::move(out.bytes)});
  const MessageInfo info{next_id_++, sender,         out.broadcast, stored->topic, stored->type_name,
                         stored->bytes, stored->sent_at, sent_step};

  // Who is asked: a broadcast reaches whom the whole filter lets hear the sender (the others
  // are not drops); a directed message to an agent the filter excludes is a drop by the stage
  // that excluded it.
  candidates_.clear();
  const std::size_t n = views_.size();
  if (out.broadcast) {
    if (chain_.size() == 0 || tables_.back().hears_everyone(sender)) {
      for (AgentId r = 0; r < n; ++r)
        if (r != sender) candidates_.push_back({r, 0.0, true});
    } else {
      for (AgentId r : tables_.back().receivers(sender))
        if (r != sender) candidates_.push_back({r, 0.0, true});
    }
  } else {
    for (AgentId r : out.to) {
      std::size_t excluded_by = chain_.size();
      for (std::size_t k = 0; k < chain_.size() && excluded_by == chain_.size(); ++k)
        if (!tables_[k].allows(sender, r)) excluded_by = k;
      if (excluded_by < chain_.size()) {
        drop(sender, excluded_by, "filtered");
      } else {
        candidates_.push_back({r, 0.0, true});
      }
    }
  }

  // Every stage sees the message enter, even when nobody is left to hear it (a sender still
  // transmits); Verdict::delay() is always the delay accumulated so far along the chain.
  Verdict verdict;
  std::size_t alive = candidates_.size();
  double message_delay = 0;
  for (std::size_t k = 0; k < chain_.size(); ++k) {
    verdict.reset(message_delay);
    chain_.stage(k).receive(info, verdict);
    if (verdict.dropped()) {
      drop(sender, k, verdict.reason(), alive);
      alive = 0;
      break;
    }
    message_delay = verdict.delay();
    for (Candidate& c : candidates_) {
      if (!c.alive) continue;
      verdict.reset(message_delay + c.delay);
      chain_.stage(k).forward(info, c.receiver, verdict);
      if (verdict.dropped()) {
        c.alive = false;
        --alive;
        drop(sender, k, verdict.reason());
      } else {
        c.delay = verdict.delay() - message_delay;
      }
    }
  }
  if (alive == 0) return;
  const double dt = world_->time_step;
  for (const Candidate& c : candidates_) {
    if (!c.alive) continue;
    const double total = c.delay + message_delay;
    const auto steps = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(std::max(0.0, total) / dt)));
    pending_[sent_step + steps].push_back({c.receiver, stored});
    ++stats_.in_flight;
  }
}

void MessageRouter::deliver(std::vector<Mailbox>& mailboxes, std::uint64_t step, double time) {
  while (!pending_.empty() && pending_.begin()->first <= step) {
    for (Pending& p : pending_.begin()->second) {
      const SharedMessage& m = *p.message;
      --stats_.in_flight;
      ++stats_.delivered;
      stats_.bytes_delivered += m.bytes.size();
      stats_.agents[m.sender].delivered += 1;
      stats_.agents[p.receiver].received += 1;
      stats_.agents[p.receiver].bytes_received += m.bytes.size();
      stats_.delay_steps[step - m.sent_step] += 1;
      mailboxes[p.receiver].inbox.push_back({std::move(p.message), time});
    }
    pending_.erase(pending_.begin());
  }
}

}  // namespace ascari
