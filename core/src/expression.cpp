#include "expression.hpp"

#include "random.hpp"

#include <muParser.h>

#include <cmath>

namespace ascari {

struct CompiledExpressions::Parser {
  mu::Parser parser;
};

namespace {

double atan2_of(double y, double x) { return std::atan2(y, x); }
double hypot_of(double x, double y) { return std::hypot(x, y); }
double fmod_of(double x, double y) { return std::fmod(x, y); }
double floor_of(double x) { return std::floor(x); }
double ceil_of(double x) { return std::ceil(x); }
double wrap_angle(double a) { return std::remainder(a, 6.283185307179586); }
double rand_between(void* stream, double a, double b) { return static_cast<RandomStream*>(stream)->uniform(a, b); }

void add_functions(mu::Parser& p) {
  p.DefineFun("atan2", atan2_of);
  p.DefineFun("hypot", hypot_of);
  p.DefineFun("fmod", fmod_of);
  p.DefineFun("floor", floor_of);
  p.DefineFun("ceil", ceil_of);
  p.DefineFun("wrap", wrap_angle);
  p.DefineConst("pi", 3.141592653589793);
}

[[noreturn]] void rethrow(const mu::Parser::exception_type& e) {
  throw ExpressionError(e.GetMsg(), e.GetPos() < 0 ? 0 : static_cast<int>(e.GetPos()));
}

void define_all(mu::Parser& p, const std::vector<std::string>& names, double* storage, const NamedValues& constants) {
  add_functions(p);
  for (const auto& [name, value] : constants) p.DefineConst(name, value);
  for (std::size_t k = 0; k < names.size(); ++k) p.DefineVar(names[k], storage + k);
}

}  // namespace

CompiledExpressions::CompiledExpressions(const std::vector<std::string>& expressions,
                                         const std::vector<std::string>& variable_names, const NamedValues& constants)
    : variables_(variable_names.size(), 0.0), parser_(std::make_unique<Parser>()), count_(expressions.size()) {
  try {
    define_all(parser_->parser, variable_names, variables_.data(), constants);
    std::string joined;
    for (const std::string& e : expressions) joined += (joined.empty() ? "" : ",") + ("(" + e + ")");
    parser_->parser.SetExpr(joined);
    int n = 0;
    parser_->parser.Eval(n);  // compiles to bytecode now, not in the first step
    if (static_cast<std::size_t>(n) != count_)
      throw ExpressionError("expected " + std::to_string(count_) + " results, got " + std::to_string(n), 0);
  } catch (const mu::Parser::exception_type& e) {
    rethrow(e);
  }
}

CompiledExpressions::~CompiledExpressions() = default;

void CompiledExpressions::evaluate(std::span<double> results) {
  int n = 0;
  const double* values = parser_->parser.Eval(n);
  for (std::size_t k = 0; k < count_; ++k) results[k] = values[k];
}

void check_expression(const std::string& expression, const std::vector<std::string>& variable_names,
                      const NamedValues& constants) {
  std::vector<double> storage(variable_names.size(), 1.0);
  mu::Parser p;
  try {
    define_all(p, variable_names, storage.data(), constants);
    p.SetExpr(expression);
    int n = 0;
    p.Eval(n);
    if (n != 1) throw ExpressionError("expected one expression, got " + std::to_string(n), 0);
  } catch (const mu::Parser::exception_type& e) {
    rethrow(e);
  }
}

double evaluate_expression(const std::string& expression, const NamedValues& values, RandomStream* random) {
  mu::Parser p;
  try {
    add_functions(p);
    for (const auto& [name, value] : values) p.DefineConst(name, value);
    if (random) p.DefineFunUserData("rand", rand_between, random, false);
    p.SetExpr(expression);
    int n = 0;
    const double* result = p.Eval(n);
    if (n != 1) throw ExpressionError("expected one expression, got " + std::to_string(n), 0);
    return result[0];
  } catch (const mu::Parser::exception_type& e) {
    rethrow(e);
  }
}

}  // namespace ascari
