// The lockstep loop of the single-process server (the paper's Figure 3): each step gives
// every agent its state, runs the due control laws, takes their commands, integrates, then
// runs the communication phases. Control laws run on a worker pool, a chunk of agents per
// thread; agents are independent within a step, so the result is the same for any thread
// count. Real agents (SIMULATED: 0) are neither controlled nor integrated here: their state
// is what they report (see RealAgents).
#pragma once

#include "control_law_host.hpp"
#include "ground_truth.hpp"
#include "integration.hpp"
#include "mailbox.hpp"
#include "message_router.hpp"
#include "remote_agents.hpp"
#include "state_database.hpp"
#include "world_plugin_host.hpp"
#include "worker_pool.hpp"

#include <limits>
#include <memory>
#include <vector>

namespace ascari {

class RealAgents;

class Engine {
public:
  // threads == 0: as many as the machine has cores, fewer for small worlds. remote[i]: agent
  // i's control law runs in an agent process (see attach). Loads every plugin and initialises
  // every local control law; throws ConfigError or ControlLawError.
  Engine(const WorldConfig& world, PluginLoader& plugins, unsigned threads = 1, std::vector<bool> remote = {});
  ~Engine();
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  // Where the commands of remote agents come from; must outlive the engine's steps.
  void attach(RemoteAgents* remote) { remote_ = remote; }
  // Where the states and messages of real agents come from and their messages go; must
  // outlive the engine's steps. Without it they stay at their INITIAL state.
  void attach(RealAgents* real) { real_ = real; }
  const RealAgents* real_agents() const { return real_; }
  StateDatabase& database() { return database_; }

  // One TIME_STEP. Throws ControlLawError; the database then still holds the previous step's
  // clock, and the run must stop.
  void step();
  // Initial states, zero commands, step 0; control laws are told to reset.
  void reset();
  // Calls destroy() on every control law (also done by the destructor).
  void finish();

  const StateDatabase& database() const { return database_; }
  const MessageStats& message_stats() const { return router_.stats(); }
  // Off by default (they cost a little per message); see MessageEvent. Each call with true
  // keeps them until a call with false: a trace and the observers ask separately.
  void keep_message_events(bool keep) { router_.keep_events(keep); }
  const std::vector<MessageEvent>& message_events() const { return router_.events(); }
  // Who could hear whom at the last control step (see MessageRouter::filter): for viewers.
  const MessageRouter& router() const { return router_; }
  const AgentDirectory& directory() const { return directory_; }
  TopicDirectory& topics() { return topics_; }
  const WorldConfig& world() const { return *world_; }
  unsigned threads() const { return pool_.size(); }
  // Agent i's control law in this process, or null (no CONTROLLER, or it runs in an agent
  // process); between steps, for what it publishes (its drawings).
  const ControlLawHost* control_law(std::size_t i) const { return control_laws_[i].get(); }
  // What agent i's control law published, wherever it runs (in an agent process: as its last
  // commands brought it); null when it has no control law or published nothing yet. Drawings
  // of i = N + k: the k-th world plugin's.
  const Drawings* drawings(std::size_t i) const;
  const Metrics* metrics(std::size_t i) const;
  // The WORLD_PLUGINS, in order; their sender ids follow the agents'.
  const std::vector<std::unique_ptr<WorldPluginHost>>& world_plugins() const { return world_plugins_; }
  // Distances and collisions on the true states, up to the last step.
  const GroundTruthStats& ground_truth() const { return ground_truth_.stats(); }

private:
  void control(std::size_t begin, std::size_t end, double t, std::uint64_t k);
  void prefetch_control(std::size_t i, std::size_t end, double t) const;
  void update_world();  // before the control laws, at a control step
  void integrate(unsigned worker, std::size_t begin, std::size_t end, double t);
  // The pass over every agent, on the pool's threads; `beside`, a job independent of it, on
  // another thread (after the pass, with one thread).
  template <class Pass>
  void for_all_agents(const Pass& pass, const std::function<void()>* beside = nullptr);

  const WorldConfig* world_;
  StateDatabase database_;
  AgentDirectory directory_;
  TopicDirectory topics_;
  std::vector<Mailbox> mailboxes_;
  // One per agent, side by side: the control pass checks every agent's port for mail at
  // every step, and a line of a dense array costs no cache miss of its own. Reserved for all
  // agents before any is made, so the laws' references to them stay valid.
  std::vector<MailboxPort> ports_;
  MessageRouter router_;
  std::vector<std::shared_ptr<const BehaviorModel>> models_;
  // Consecutive simulated agents of one behaviour, whose states and commands lie side by side
  // in the database: integrated together. Real agents are in none.
  struct IntegrationRun {
    std::size_t begin, end, behavior;
  };
  std::vector<IntegrationRun> integration_runs_;
  std::vector<std::unique_ptr<ControlLawHost>> control_laws_;  // null for agents without CONTROLLER
  std::vector<ControlLaw*> laws_;  // theirs, side by side for the control pass; null as above
  // Per agent, side by side: whether the control pass may pass an agent by without mail.
  struct Idle {
    double until = -std::numeric_limits<double>::infinity();  // what its law asked (ControlStep::idle_until)
    bool inbox_untaken = false;  // its port must still sort what was delivered (MailboxPort::holds_untaken_inbox)
  };
  std::vector<Idle> idle_;
  std::vector<std::unique_ptr<WorldPluginHost>> world_plugins_;
  std::vector<Workspace> workspaces_;                          // one per thread
  WorkerPool pool_;
  GroundTruth ground_truth_;
  RemoteAgents* remote_ = nullptr;
  RealAgents* real_ = nullptr;
  bool finished_ = false;
};

unsigned choose_thread_count(unsigned requested, std::size_t agents);

}  // namespace ascari
