// ns per agent-step of one integration step (expression map vs native plugin, Euler vs RK4)
// and of one control-law call, over a ring of 1,000 agents.
#include "control_law_host.hpp"
#include "integration.hpp"
#include "mailbox.hpp"
#include "scenario.hpp"
#include "state_database.hpp"

#include <benchmark/benchmark.h>

namespace {

using namespace ascari;

void integrate(benchmark::State& bench, bool native, Integrator method) {
  WorldConfig world = parse_world(bench::ring_world(1000, native, false), "ring.yaml", {});
  PluginLoader plugins({ASCARI_PLUGIN_DIR});
  auto model = std::make_shared<const BehaviorModel>(world.behaviors[0], world, plugins);
  Workspace workspace({model});
  StateDatabase db(world);
  for (std::size_t i = 0; i < db.size(); ++i) db.command(i)[0] = 1.0, db.command(i)[1] = 0.1;
  for (auto _ : bench) {
    // As the engine does: every agent of the behaviour at once.
    integrate_agents(method, workspace.evaluator(0), 0.0, 0.001, db.size(), db.states(0, db.size()), db.commands(0, db.size()), workspace);
    benchmark::ClobberMemory();
  }
  bench.SetItemsProcessed(bench.iterations() * static_cast<std::int64_t>(db.size()));
  bench.counters["ns_per_agent_step"] =
      benchmark::Counter(static_cast<double>(bench.iterations() * db.size()), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void control(benchmark::State& bench) {
  WorldConfig world = parse_world(bench::ring_world(1000, true), "ring.yaml", {});
  PluginLoader plugins({ASCARI_PLUGIN_DIR});
  StateDatabase db(world);
  std::vector<std::string> names;
  for (const AgentConfig& a : world.agents) names.push_back(a.name);
  const AgentDirectory directory(names);
  TopicDirectory topics;
  std::vector<Mailbox> mailboxes(world.agents.size());
  std::vector<std::unique_ptr<MailboxPort>> ports;
  std::vector<std::unique_ptr<ControlLawHost>> laws;
  for (std::uint32_t i = 0; i < world.agents.size(); ++i) {
    ports.push_back(std::make_unique<MailboxPort>(directory, topics, i, mailboxes[i]));
    laws.push_back(std::make_unique<ControlLawHost>(world, world.agents[i], plugins, *ports[i]));
  }
  for (auto& law : laws) law->init();
  for (auto _ : bench) {
    for (std::size_t i = 0; i < db.size(); ++i) laws[i]->control(0.0, 0, db.state(i), db.command(i), false);
    benchmark::ClobberMemory();
  }
  bench.SetItemsProcessed(bench.iterations() * static_cast<std::int64_t>(db.size()));
  bench.counters["ns_per_agent_step"] =
      benchmark::Counter(static_cast<double>(bench.iterations() * db.size()), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

}  // namespace

BENCHMARK_CAPTURE(integrate, euler_expression_map, false, ascari::Integrator::euler);
BENCHMARK_CAPTURE(integrate, euler_native_plugin, true, ascari::Integrator::euler);
BENCHMARK_CAPTURE(integrate, rk4_expression_map, false, ascari::Integrator::rk4);
BENCHMARK_CAPTURE(integrate, rk4_native_plugin, true, ascari::Integrator::rk4);
BENCHMARK(control)->Name("control_law_go_to_goal");
BENCHMARK_MAIN();
