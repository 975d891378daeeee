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
//
// evaluate_batch() computes them for up to batch_size sets of variables at once, each
// bytecode instruction over the whole batch: the same operations on the same doubles as
// evaluate(), so the same results bit for bit, without muparser's dispatch per instruction and
// evaluation (most of its cost for short expressions). Programs it cannot run that way
// (if-then-else, assignments, string or bulk functions) are evaluated one set at a time.
class CompiledExpressions {
public:
  static constexpr std::size_t batch_size = 64;

  CompiledExpressions(const std::vector<std::string>& expressions, const std::vector<std::string>& variable_names,
                      const NamedValues& constants);
  ~CompiledExpressions();
  CompiledExpressions(const CompiledExpressions&) = delete;
  CompiledExpressions& operator=(const CompiledExpressions&) = delete;

  std::size_t size() const { return count_; }

  // The variables, in the order of variable_names: write them, then evaluate.
  std::span<double> variables() { return variables_; }
  void evaluate(std::span<double> results);

  // Variable k of the batch's set j is batch_column(k)[j]: write them, then evaluate_batch.
  std::span<double> batch_column(std::size_t variable) { return {columns_.data() + variable * batch_size, batch_size}; }
  // Sets 0 .. count - 1 (count <= batch_size): result e of set j goes to results[j * size() + e].
  void evaluate_batch(std::size_t count, double* results);

private:
  struct Parser;
  std::vector<double> variables_;
  std::vector<double> columns_;  // batch_size values per variable
  std::unique_ptr<Parser> parser_;
  std::size_t count_;
};

// Throws ExpressionError when the expression is not valid over these names.
void check_expression(const std::string& expression, const std::vector<std::string>& variable_names,
                      const NamedValues& constants);

// Evaluates once, with rand(a, b) drawing from `random` (may be null: then rand is unknown).
double evaluate_expression(const std::string& expression, const NamedValues& values, RandomStream* random);

// The same, expression after expression, with parsers built once: building one (its functions,
// operators and character sets) costs several times an evaluation, and a world of 10,000
// agents evaluates some 40,000 INITIAL values and parameters. Not thread-safe.
class ExpressionEvaluator {
public:
  ExpressionEvaluator();
  ~ExpressionEvaluator();
  ExpressionEvaluator(const ExpressionEvaluator&) = delete;
  ExpressionEvaluator& operator=(const ExpressionEvaluator&) = delete;

  double evaluate(const std::string& expression, const NamedValues& values, RandomStream* random);

private:
  struct Parsers;
  std::unique_ptr<Parsers> parsers_;
};

}  // namespace ascari
