// How agents' states advance in time: each behaviour's x' = f(t, x, u) (expressions or a
// dynamics plugin), the fixed-step integrators, and the per-agent dynamics module: integrated
// here, or (real robots) taken from outside.
#pragma once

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
  virtual void evaluate(double t, std::span<const double> x, std::span<const double> u, std::span<double> xdot) = 0;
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

// What one thread needs to advance agents: an evaluator per behaviour and scratch vectors, all
// made up front so that a step allocates nothing.
class Workspace {
public:
  Workspace(const std::vector<std::shared_ptr<const BehaviorModel>>& models);
  DerivativeFunction& evaluator(std::size_t behavior) { return *evaluators_[behavior]; }
  std::span<double> scratch(std::size_t which, std::size_t size) { return {scratch_[which].data(), size}; }

private:
  std::vector<std::unique_ptr<DerivativeFunction>> evaluators_;
  std::vector<std::vector<double>> scratch_;
};

// One fixed step of x' = f(t, x, u) with u held constant.
void integrate_step(Integrator method, DerivativeFunction& f, double t, double dt, std::span<double> x,
                    std::span<const double> u, Workspace& workspace);

// How one agent's state moves from t to t + dt: integrated here, or (for real robots)
// received from outside.
class DynamicsModule {
public:
  virtual ~DynamicsModule() = default;
  virtual void advance(double t, double dt, std::span<double> x, std::span<const double> u, Workspace& workspace) = 0;
};

class IntegratedDynamics final : public DynamicsModule {
public:
  IntegratedDynamics(std::size_t behavior, Integrator method) : behavior_(behavior), method_(method) {}
  void advance(double t, double dt, std::span<double> x, std::span<const double> u, Workspace& workspace) override {
    integrate_step(method_, workspace.evaluator(behavior_), t, dt, x, u, workspace);
  }

private:
  std::size_t behavior_;
  Integrator method_;
};

// The paper's external robot state receiver: the state is what the robot last reported
// (written into the database between steps), so a step leaves it as it is.
class ExternalState final : public DynamicsModule {
public:
  void advance(double, double, std::span<double>, std::span<const double>, Workspace&) override {}
};

}  // namespace ascari
