#include "integration.hpp"

#include <algorithm>

namespace ascari {

namespace {

class ExpressionDerivative final : public DerivativeFunction {
public:
  ExpressionDerivative(const std::vector<std::string>& equations, const std::vector<std::string>& variables,
                       const NamedValues& constants, std::size_t states, std::size_t commands)
      : program_(equations, variables, constants), states_(states), commands_(commands) {}
  void evaluate_many(double t, std::size_t count, const double* x, const double* u, double* xdot) override {
    for (std::size_t first = 0; first < count; first += CompiledExpressions::batch_size) {
      const std::size_t agents = std::min(CompiledExpressions::batch_size, count - first);
      gather(x + first * states_, states_, agents, 0);
      gather(u + first * commands_, commands_, agents, states_);
      std::fill_n(program_.batch_column(states_ + commands_).data(), agents, t);
      program_.evaluate_batch(agents, xdot + first * states_);
    }
  }

private:
  // Agent after agent to one column per variable, from column `first_variable` on.
  void gather(const double* rows, std::size_t width, std::size_t agents, std::size_t first_variable) {
    for (std::size_t k = 0; k < width; ++k) {
      double* column = program_.batch_column(first_variable + k).data();
      for (std::size_t j = 0; j < agents; ++j) column[j] = rows[j * width + k];
    }
  }

  CompiledExpressions program_;  // variables: states, commands, t
  std::size_t states_;
  std::size_t commands_;
};

class PluginDerivative final : public DerivativeFunction {
public:
  PluginDerivative(std::shared_ptr<const Dynamics> plugin, std::size_t states, std::size_t commands)
      : plugin_(std::move(plugin)), states_(states), commands_(commands) {}
  void evaluate_many(double t, std::size_t count, const double* x, const double* u, double* xdot) override {
    for (std::size_t a = 0; a < count; ++a)
      plugin_->derivative(t, {x + a * states_, states_}, {u + a * commands_, commands_}, {xdot + a * states_, states_});
  }

private:
  std::shared_ptr<const Dynamics> plugin_;
  std::size_t states_;
  std::size_t commands_;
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
  if (plugin_) return std::make_unique<PluginDerivative>(plugin_, states_.size(), commands_.size());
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
  scratch_size_ = batch * largest;
  scratch_.assign(5 * scratch_size_, 0.0);
}

namespace {

// Up to Workspace::batch agents of n state values each.
void integrate_batch(Integrator method, DerivativeFunction& f, double t, double dt, std::size_t agents, std::size_t n, double* x,
                     const double* u, Workspace& workspace) {
  const std::size_t values = agents * n;
  double* k1 = workspace.scratch(0);
  if (method == Integrator::euler) {
    f.evaluate_many(t, agents, x, u, k1);
    for (std::size_t j = 0; j < values; ++j) x[j] += dt * k1[j];
    return;
  }
  double *k2 = workspace.scratch(1), *k3 = workspace.scratch(2), *k4 = workspace.scratch(3), *probe = workspace.scratch(4);
  f.evaluate_many(t, agents, x, u, k1);
  for (std::size_t j = 0; j < values; ++j) probe[j] = x[j] + 0.5 * dt * k1[j];
  f.evaluate_many(t + 0.5 * dt, agents, probe, u, k2);
  for (std::size_t j = 0; j < values; ++j) probe[j] = x[j] + 0.5 * dt * k2[j];
  f.evaluate_many(t + 0.5 * dt, agents, probe, u, k3);
  for (std::size_t j = 0; j < values; ++j) probe[j] = x[j] + dt * k3[j];
  f.evaluate_many(t + dt, agents, probe, u, k4);
  for (std::size_t j = 0; j < values; ++j) x[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
}

}  // namespace

void integrate_agents(Integrator method, DerivativeFunction& f, double t, double dt, std::size_t count, std::span<double> states,
                      std::span<const double> commands, Workspace& workspace) {
  if (count == 0) return;
  const std::size_t n = states.size() / count, m = commands.size() / count;
  for (std::size_t first = 0; first < count; first += Workspace::batch) {
    const std::size_t agents = std::min(Workspace::batch, count - first);
    integrate_batch(method, f, t, dt, agents, n, states.data() + first * n, commands.data() + first * m, workspace);
  }
}

}  // namespace ascari
