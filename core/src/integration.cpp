#include "integration.hpp"

#include <algorithm>

namespace ascari {

namespace {

class ExpressionDerivative final : public DerivativeFunction {
public:
  ExpressionDerivative(const std::vector<std::string>& equations, const std::vector<std::string>& variables,
                       const NamedValues& constants, std::size_t states, std::size_t commands)
      : program_(equations, variables, constants), states_(states), commands_(commands) {
    block_ = program_.variables();
  }
  void evaluate(double t, std::span<const double> x, std::span<const double> u, std::span<double> xdot) override {
    std::copy_n(x.data(), states_, block_.data());
    std::copy_n(u.data(), commands_, block_.data() + states_);
    block_[states_ + commands_] = t;
    program_.evaluate(xdot);
  }

private:
  CompiledExpressions program_;
  std::span<double> block_;  // states, commands, t
  std::size_t states_;
  std::size_t commands_;
};

class PluginDerivative final : public DerivativeFunction {
public:
  explicit PluginDerivative(std::shared_ptr<const Dynamics> plugin) : plugin_(std::move(plugin)) {}
  void evaluate(double t, std::span<const double> x, std::span<const double> u, std::span<double> xdot) override {
    plugin_->derivative(t, x, u, xdot);
  }

private:
  std::shared_ptr<const Dynamics> plugin_;
};

}  // namespace

BehaviorModel::BehaviorModel(const BehaviorConfig& behavior, const WorldConfig& world, PluginLoader& plugins)
    : states_(behavior.states), commands_(behavior.commands), equations_(behavior.equations), constants_(world.constants) {
  if (behavior.dynamics_plugin.empty()) return;
  try {
    std::shared_ptr<Dynamics> plugin = plugins.create<Dynamics>(behavior.dynamics_plugin);
    plugin->init(DynamicsSetup{behavior.name, behavior.states, behavior.commands, world.world});
    plugin_ = std::move(plugin);
  } catch (const std::exception& e) {
    throw ConfigError(behavior.dynamics_where, "dynamics of behaviour '" + behavior.name + "': " + e.what());
  }
}

std::unique_ptr<DerivativeFunction> BehaviorModel::make_evaluator() const {
  if (plugin_) return std::make_unique<PluginDerivative>(plugin_);
  std::vector<std::string> variables = states_;
  variables.insert(variables.end(), commands_.begin(), commands_.end());
  variables.push_back("t");
  return std::make_unique<ExpressionDerivative>(equations_, variables, constants_, states_.size(), commands_.size());
}

Workspace::Workspace(const std::vector<std::shared_ptr<const BehaviorModel>>& models) {
  std::size_t largest = 1;
  for (const auto& m : models) {
    evaluators_.push_back(m->make_evaluator());
    largest = std::max(largest, m->state_count());
  }
  scratch_.assign(5, std::vector<double>(largest, 0.0));
}

void integrate_step(Integrator method, DerivativeFunction& f, double t, double dt, std::span<double> x,
                    std::span<const double> u, Workspace& workspace) {
  const std::size_t n = x.size();
  std::span<double> k1 = workspace.scratch(0, n);
  if (method == Integrator::euler) {
    f.evaluate(t, x, u, k1);
    for (std::size_t j = 0; j < n; ++j) x[j] += dt * k1[j];
    return;
  }
  std::span<double> k2 = workspace.scratch(1, n), k3 = workspace.scratch(2, n), k4 = workspace.scratch(3, n);
  std::span<double> probe = workspace.scratch(4, n);
  f.evaluate(t, x, u, k1);
  for (std::size_t j = 0; j < n; ++j) probe[j] = x[j] + 0.5 * dt * k1[j];
  f.evaluate(t + 0.5 * dt, probe, u, k2);
  for (std::size_t j = 0; j < n; ++j) probe[j] = x[j] + 0.5 * dt * k2[j];
  f.evaluate(t + 0.5 * dt, probe, u, k3);
  for (std::size_t j = 0; j < n; ++j) probe[j] = x[j] + dt * k3[j];
  f.evaluate(t + dt, probe, u, k4);
  for (std::size_t j = 0; j < n; ++j) x[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
}

}  // namespace ascari
