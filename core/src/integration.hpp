// How agents' states advance in time: each behaviour's x' = f(t, x, u) (expressions or a
// dynamics plugin) and the fixed-step integrators, over many agents of a behaviour at once.
#pragma once

#include "expression.hpp"
#include "plugin_loader.hpp"
#include "world.hpp"

#include <ascari/dynamics.hpp>

#include <memory>
#include <span>
#include <vector>

namespace ascari {

// Evaluates one behaviour's f. One per thread: expression evaluators keep their own buffers.
class DerivativeFunction {
public:
  virtual ~DerivativeFunction() = default;
  // f of `count` agents whose states, commands and derivatives lie one agent after the other:
  // agent a's at x[a * states], u[a * commands], xdot[a * states].
  virtual void evaluate_many(double t, std::size_t count, const double* x, const double* u, double* xdot) = 0;
  void evaluate(double t, std::span<const double> x, std::span<const double> u, std::span<double> xdot) {
    evaluate_many(t, 1, x.data(), u.data(), xdot.data());
  }
};

// One behaviour's dynamics, shared by every agent and thread; hands out per-thread evaluators.
class BehaviorModel {
public:
  BehaviorModel(const BehaviorConfig& behavior, const WorldConfig& world, PluginLoader& plugins);  // throws ConfigError
  std::unique_ptr<DerivativeFunction> make_evaluator() const;
  std::size_t state_count() const { return states_.size(); }
  std::size_t command_count() const { return commands_.size(); }

private:
  std::vector<std::string> states_;
  std::vector<std::string> commands_;
  std::vector<std::string> equations_;
  NamedValues constants_;
  std::shared_ptr<const Dynamics> plugin_;
};

// What one thread needs to advance agents: an evaluator per behaviour and scratch space for a
// batch of agents, all made up front so that a step allocates nothing.
class Workspace {
public:
  // Agents integrated together: as many as an expression evaluator takes at once.
  static constexpr std::size_t batch = CompiledExpressions::batch_size;

  Workspace(const std::vector<std::shared_ptr<const BehaviorModel>>& models);
  DerivativeFunction& evaluator(std::size_t behavior) { return *evaluators_[behavior]; }
  // One of five arrays of `size` values (at most batch * the largest state count).
  double* scratch(std::size_t which) { return scratch_.data() + which * scratch_size_; }

private:
  std::vector<std::unique_ptr<DerivativeFunction>> evaluators_;
  std::size_t scratch_size_ = 0;
  std::vector<double> scratch_;
};

// One fixed step of x' = f(t, x, u) with u held constant, for `count` agents of one behaviour
// whose states and commands lie one agent after the other; each agent's result is the same
// as if it were integrated alone.
void integrate_agents(Integrator method, DerivativeFunction& f, double t, double dt, std::size_t count, std::span<double> states,
                      std::span<const double> commands, Workspace& workspace);
inline void integrate_step(Integrator method, DerivativeFunction& f, double t, double dt, std::span<double> x,
                           std::span<const double> u, Workspace& workspace) {
  integrate_agents(method, f, t, dt, 1, x, u, workspace);
}

// One agent's state integrated over time, on its own (an emulated robot).
class IntegratedDynamics {
public:
  IntegratedDynamics(std::size_t behavior, Integrator method) : behavior_(behavior), method_(method) {}
  void advance(double t, double dt, std::span<double> x, std::span<const double> u, Workspace& workspace) {
    integrate_step(method_, workspace.evaluator(behavior_), t, dt, x, u, workspace);
  }

private:
  std::size_t behavior_;
  Integrator method_;
};

}  // namespace ascari
