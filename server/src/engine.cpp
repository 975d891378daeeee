#include "engine.hpp"

#include <algorithm>
#include <thread>

namespace ascari {

unsigned choose_thread_count(unsigned requested, std::size_t agents) {
  if (requested > 0) return requested;
  // Below a few hundred agents a step is shorter than waking a thread.
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  return static_cast<unsigned>(std::clamp<std::size_t>(agents / 256, 1, cores));
}

Engine::Engine(const WorldConfig& world, PluginLoader& plugins, unsigned threads)
    : world_(&world), database_(world), pool_(choose_thread_count(threads, world.agents.size())) {
  for (const BehaviorConfig& b : world.behaviors) models_.push_back(std::make_shared<const BehaviorModel>(b, world, plugins));
  for (const AgentConfig& a : world.agents) {
    dynamics_.push_back(std::make_unique<IntegratedDynamics>(a.behavior, world.integrator));
    control_laws_.push_back(a.controller.empty() ? nullptr : std::make_unique<ControlLawHost>(world, a, plugins));
  }
  for (unsigned w = 0; w < pool_.size(); ++w) workspaces_.emplace_back(models_);
  for (auto& law : control_laws_)
    if (law) law->init();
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
}

void Engine::advance(unsigned worker, std::size_t begin, std::size_t end, double t, std::uint64_t k, bool control_due) {
  Workspace& workspace = workspaces_[worker];
  const double dt = world_->time_step;
  for (std::size_t i = begin; i < end; ++i) {
    const std::span<double> x = database_.state(i);
    const std::span<double> u = database_.command(i);
    if (control_due && control_laws_[i]) control_laws_[i]->control(t, k, x, u);
    dynamics_[i]->advance(t, dt, x, u, workspace);
  }
}

void Engine::step() {
  const std::uint64_t k = database_.step();
  const double t = database_.time();
  const bool control_due = k % world_->control_every == 0;
  const std::size_t n = database_.size();
  if (pool_.size() == 1) {
    advance(0, 0, n, t, k, control_due);
  } else {
    pool_.run(n, [&](unsigned worker, std::size_t begin, std::size_t end) { advance(worker, begin, end, t, k, control_due); });
  }
  // Communication phases (channel filter update, message forwarding) join here with the
  // communication facility.
  database_.set_clock(k + 1, static_cast<double>(k + 1) * world_->time_step);
}

void Engine::reset() {
  database_.reset(*world_);
  for (auto& law : control_laws_)
    if (law) law->reset();
}

}  // namespace ascari
