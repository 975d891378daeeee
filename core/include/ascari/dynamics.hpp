// Dynamics as code: a plugin computing x' = f(t, x, u) for one behaviour, the alternative to a
// DYNAMIC_MAP of expressions. The simulator integrates it with the world's INTEGRATOR.
#pragma once

#include <ascari/plugin.hpp>
#include <ascari/value.hpp>

#include <span>
#include <string>
#include <vector>

namespace ascari {

struct DynamicsSetup {
  std::string behavior;
  std::vector<std::string> states;    // x, in this order
  std::vector<std::string> commands;  // u, in this order
  Parameters world;                   // the world variables

  // Index of a state or command by name; throws naming the behaviour when absent.
  std::size_t state(std::string_view name) const { return index_of(states, name, "state"); }
  std::size_t command(std::string_view name) const { return index_of(commands, name, "control command"); }

private:
  std::size_t index_of(const std::vector<std::string>& names, std::string_view name, const char* what) const {
    for (std::size_t k = 0; k < names.size(); ++k)
      if (names[k] == name) return k;
    throw std::invalid_argument("behaviour '" + behavior + "' has no " + what + " '" + std::string(name) + "'");
  }
};

class Dynamics {
public:
  using PluginBase = Dynamics;
  static constexpr PluginKind plugin_kind = PluginKind::dynamics;

  virtual ~Dynamics() = default;
  // Once per behaviour that names this plugin; throw to refuse states or commands it cannot serve.
  virtual void init(const DynamicsSetup& /*setup*/) {}
  // Called for many agents, possibly from several threads at once: must not modify the object
  // and must not allocate.
  virtual void derivative(double t, std::span<const double> x, std::span<const double> u,
                          std::span<double> xdot) const = 0;
};

}  // namespace ascari
