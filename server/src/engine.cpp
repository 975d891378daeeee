#include "engine.hpp"

#include "real_agents.hpp"

#include <algorithm>
#include <thread>

namespace ascari {

unsigned choose_thread_count(unsigned requested, std::size_t agents) {
  if (requested > 0) return requested;
  // Below a few hundred agents a step is shorter than waking a thread.
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  return static_cast<unsigned>(std::clamp<std::size_t>(agents / 256, 1, cores));
}

Engine::Engine(const WorldConfig& world, PluginLoader& plugins, unsigned threads, std::vector<bool> remote)
    : world_(&world), database_(world), directory_(world.sender_names), mailboxes_(world.agents.size()),
      router_(world, database_, directory_, topics_, ChannelChains(world, plugins)), pool_(choose_thread_count(threads, world.agents.size())),
      ground_truth_(database_, world.collision_distance) {
  remote.resize(world.agents.size(), false);
  ports_.reserve(world.agents.size());
  for (const BehaviorConfig& b : world.behaviors) models_.push_back(std::make_shared<const BehaviorModel>(b, world, plugins));
  for (std::size_t i = 0; i < world.agents.size(); ++i) {
    const AgentConfig& a = world.agents[i];
    // A real agent's state comes from outside, and its law runs in its own process.
    if (a.simulated) {
      const bool extends_run = !integration_runs_.empty() && integration_runs_.back().end == i && integration_runs_.back().behavior == a.behavior;
      if (extends_run) {
        ++integration_runs_.back().end;
      } else {
        integration_runs_.push_back({i, i + 1, a.behavior});
      }
    }
    const bool local_law = !a.controller.empty() && !remote[i] && a.simulated;
    ports_.emplace_back(directory_, topics_, static_cast<std::uint32_t>(i), mailboxes_[i]);
    control_laws_.push_back(local_law ? std::make_unique<ControlLawHost>(world, a, plugins, ports_[i]) : nullptr);
    // Initialised here, not after the loop: what an agent allocates then lies next to its
    // host in memory, and the step visits agents in this order. With 10,000 agents
    // that halves the cache misses of a control pass.
    if (control_laws_.back()) control_laws_.back()->init();
    laws_.push_back(control_laws_.back() ? &control_laws_.back()->law() : nullptr);
  }
  idle_.resize(world.agents.size());
  for (unsigned w = 0; w < pool_.size(); ++w) workspaces_.emplace_back(models_);
  for (std::size_t k = 0; k < world.world_plugins.size(); ++k) {
    world_plugins_.push_back(std::make_unique<WorldPluginHost>(world, k, plugins, directory_, topics_));
    world_plugins_.back()->init();
  }
}

Engine::~Engine() {
  try {
    finish();
  } catch (...) {
    // A failing destroy() must not turn into a terminate; finish() reports it when called.
  }
}

void Engine::finish() {
  if (finished_) return;
  finished_ = true;
  for (auto& law : control_laws_)
    if (law) law->destroy();
  for (auto& w : world_plugins_) w->destroy();
}

// How many agents ahead of its step the control pass asks for an agent's law object and for
// its inbox's messages, found through what the mailbox holds. With 10,000 agents, whose lines
// are rarely in the cache, this took a third to three quarters off a step (docs/performance.md).
constexpr std::size_t prefetch_distance = 8;

void Engine::prefetch_control(std::size_t i, std::size_t end, double t) const {
  const std::size_t j = i + prefetch_distance;
  if (j >= end) return;
  if (!ControlLawHost::runs(t, idle_[j].until, !mailboxes_[j].inbox.empty())) return;  // passed by
  if (const ControlLaw* law = laws_[j]) ControlLawHost::prefetch(*law);
  for (const IncomingMessage& m : mailboxes_[j].inbox.messages) {
    __builtin_prefetch(m.bytes.data());
    __builtin_prefetch(m.sender_name.data());
  }
}

void Engine::control(std::size_t begin, std::size_t end, double t, std::uint64_t k) {
  for (std::size_t i = begin; i < end; ++i) {
    prefetch_control(i, end, t);
    if (!laws_[i] || database_.frozen(i)) continue;
    Idle& idle = idle_[i];
    if (!ControlLawHost::runs(t, idle.until, !mailboxes_[i].inbox.empty())) {
      // Its port is not even looked at, unless it must sort what the law left untaken.
      if (idle.inbox_untaken) {
        ports_[i].accept();
        idle.inbox_untaken = false;
      }
      continue;
    }
    ports_[i].accept();
    // The host's object is not read: its law's address is at hand.
    idle.until = control_laws_[i]->control(*laws_[i], t, k, database_.state(i), database_.command(i));
    idle.inbox_untaken = ports_[i].holds_untaken_inbox();
  }
}

void Engine::integrate(unsigned worker, std::size_t begin, std::size_t end, double t) {
  Workspace& workspace = workspaces_[worker];
  auto run = std::partition_point(integration_runs_.begin(), integration_runs_.end(), [&](const IntegrationRun& r) { return r.end <= begin; });
  for (; run != integration_runs_.end() && run->begin < end; ++run) {
    const std::size_t last = std::min(end, run->end);
    // Frozen agents keep their state: the stretches between them are integrated.
    for (std::size_t i = std::max(begin, run->begin); i < last;) {
      if (database_.frozen(i)) {
        ++i;
        continue;
      }
      std::size_t j = i + 1;
      while (j < last && !database_.frozen(j)) ++j;
      integrate_agents(world_->integrator, workspace.evaluator(run->behavior), t, world_->time_step, j - i, database_.states(i, j),
                       database_.commands(i, j), workspace);
      i = j;
    }
  }
}

template <class Pass>
void Engine::for_all_agents(const Pass& pass, const std::function<void()>* beside) {
  if (pool_.size() == 1) {
    pass(0, 0, database_.size());
    if (beside) (*beside)();
  } else {
    pool_.run(database_.size(), pass, beside);
  }
}

void Engine::step() {
  const std::uint64_t k = database_.step();
  const double t = database_.time();
  const bool control_due = k % world_->control_every == 0;
  const bool local_pass = !remote_ || !remote_->active();
  router_.clear_events();
  // In one pass with the control laws, the deliveries are counted beside them.
  if (control_due) router_.deliver(mailboxes_, k, t, local_pass ? MessageRouter::Counting::later : MessageRouter::Counting::now, &pool_);
  if (control_due && !world_plugins_.empty()) update_world();
  // Real agents' reports and messages in, and what was just delivered to them out.
  if (real_) real_->exchange(database_, mailboxes_, topics_, control_due);
  if (local_pass) {
    if (remote_ && (k & 255) == 0) remote_->poll();
    // Agents are independent within a step: control and integrate each in one pass.
    const std::function<void()> count = [&] { router_.count_deliveries(); };
    for_all_agents(
        [&](unsigned worker, std::size_t begin, std::size_t end) {
          if (control_due) control(begin, end, t, k);
          integrate(worker, begin, end, t);
        },
        control_due ? &count : nullptr);
  } else if (control_due) {
    // Agent processes compute while the local control laws run.
    remote_->send_states(database_, mailboxes_, topics_);
    for_all_agents([&](unsigned, std::size_t begin, std::size_t end) { control(begin, end, t, k); });
    remote_->receive_commands(database_, mailboxes_, topics_);
    for_all_agents([&](unsigned worker, std::size_t begin, std::size_t end) { integrate(worker, begin, end, t); });
  } else {
    if ((k & 255) == 0) remote_->poll();
    for_all_agents([&](unsigned worker, std::size_t begin, std::size_t end) { integrate(worker, begin, end, t); });
  }
  database_.set_clock(k + 1, static_cast<double>(k + 1) * world_->time_step);
  if (!control_due) {
    // Nothing to route: the ground truth has every thread.
    pool_.run_beside([&](const WorkerPool::Spread& spread) { ground_truth_.update(database_, spread); }, [] {});
    return;
  }
  for (auto& w : world_plugins_)
    for (std::size_t i = 0; i < mailboxes_.size(); ++i)
      for (const OutgoingMessage& m : mailboxes_[i].outbox) w->hear(m, static_cast<std::uint32_t>(i), k, t);
  // The paper's Figure 3: after integration, update the communication filter (from the states
  // at k + 1, which the channels see with that time) and forward what step k sent. Both it and
  // the ground truth only read the states and write what is their own: side by side, the
  // thread done with sorting the positions joining the parts of routing spread over the
  // threads, then looking at the pairs while the routing's one thread schedules the deliveries.
  const std::function<void()> look_at_pairs = [&] { ground_truth_.look_at_pairs(database_); };
  pool_.run_beside([&](const WorkerPool::Spread& spread) { router_.route(mailboxes_, database_, k, t, spread, &look_at_pairs); },
                   [&] { ground_truth_.sort_positions(database_); });
  for (auto& w : world_plugins_) router_.publish(w->outbox(), w->sender(), k, t);
}

void Engine::update_world() {
  const AgentStates states = router_.states_now(database_);
  for (auto& w : world_plugins_) w->update(states);
}

const Drawings* Engine::drawings(std::size_t i) const {
  if (i >= control_laws_.size()) return &world_plugins_.at(i - control_laws_.size())->drawings();
  if (const ControlLawHost* law = control_laws_[i].get()) return &law->drawings();
  const Publisher* copy = remote_ ? remote_->published(i) : nullptr;
  return copy ? &copy->drawings() : nullptr;
}

const Metrics* Engine::metrics(std::size_t i) const {
  if (const ControlLawHost* law = control_laws_[i].get()) return &law->metrics();
  const Publisher* copy = remote_ ? remote_->published(i) : nullptr;
  return copy ? &copy->metrics() : nullptr;
}

void Engine::reset() {
  database_.reset(*world_);
  ground_truth_ = GroundTruth(database_, world_->collision_distance);
  for (Mailbox& m : mailboxes_) m = Mailbox{};
  idle_.assign(idle_.size(), Idle{});
  for (auto& law : control_laws_)
    if (law) law->reset();
  for (auto& w : world_plugins_) w->reset();
}

}  // namespace ascari
