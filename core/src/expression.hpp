// Mathematical expressions (muparser): the DYNAMIC_MAP right-hand sides, INITIAL values and
// numeric parameters. Compiled once, evaluated without allocation.
#pragma once

#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace ascari {

class RandomStream;

using NamedValues = std::vector<std::pair<std::string, double>>;

// A rejected expression; position is the 0-based offset of the offending token in it.
class ExpressionError : public std::runtime_error {
public:
  ExpressionError(const std::string& message, int position) : std::runtime_error(message), position_(position) {}
  int position() const { return position_; }

private:
  int position_;
};

// Several expressions over one block of variables, compiled together into one bytecode
// program; evaluate() computes all of them in one pass. Not thread-safe: one per thread.
class CompiledExpressions {
public:
  CompiledExpressions(const std::vector<std::string>& expressions, const std::vector<std::string>& variable_names,
                      const NamedValues& constants);
  ~CompiledExpressions();
  CompiledExpressions(const CompiledExpressions&) = delete;
  CompiledExpressions& operator=(const CompiledExpressions&) = delete;

  // The variables, in the order of variable_names: write them, then evaluate.
  std::span<double> variables() { return variables_; }
  void evaluate(std::span<double> results);

private:
  struct Parser;
  std::vector<double> variables_;
  std::unique_ptr<Parser> parser_;
  std::size_t count_;
};

// Throws ExpressionError when the expression is not valid over these names.
void check_expression(const std::string& expression, const std::vector<std::string>& variable_names,
                      const NamedValues& constants);

// Evaluates once, with rand(a, b) drawing from `random` (may be null: then rand is unknown).
double evaluate_expression(const std::string& expression, const NamedValues& values, RandomStream* random);

}  // namespace ascari
