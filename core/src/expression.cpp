#include "expression.hpp"

#include "random.hpp"
#include "trig.hpp"

#include <muParser.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <optional>

namespace ascari {

namespace {

// The parsers' sine and cosine: ascari::trig's, whose doubles do not depend on how many values
// are taken together, so that the batch gives those of one by one (and translate() knows them).
double sin_of(double x) { return trig::sin(x); }
double cos_of(double x) { return trig::cos(x); }

enum class Trig { none, sin, cos };

Trig trig_of(const mu::SToken& token) {
  if (token.Cmd != mu::cmFUNC || token.Fun.argc != 1) return Trig::none;
  if (token.Fun.cb._pRawFun == reinterpret_cast<mu::erased_fun_type>(&sin_of)) return Trig::sin;
  if (token.Fun.cb._pRawFun == reinterpret_cast<mu::erased_fun_type>(&cos_of)) return Trig::cos;
  return Trig::none;
}

// One bytecode instruction as evaluate_batch() runs it over a batch.
struct Instruction {
  mu::ECmdCode code = mu::cmUNKNOWN;
  int argc = 0;                     // cmFUNC: its arguments, -n for a function of any number given n
  std::size_t variable = 0;         // cmVAR, cmVARMUL, cmVARPOWn: its column
  double factor = 0, offset = 0;    // cmVARMUL: variable * factor + offset; cmVAL: offset
  mu::generic_callable_type function{};
  // cmVAR: the variable's sine or cosine is loaded instead; cmFUNC: the function is sin or cos.
  Trig trig = Trig::none;
};

struct BatchProgram {
  std::vector<Instruction> instructions;
  std::size_t depth = 0;      // of the stack, in values per set
  std::size_t widest = 0;     // arguments of the widest function of any number of them
};

// muparser's bytecode as evaluate_batch() can run it, or nothing when it holds an instruction
// that needs to run one set at a time (jumps of if-then-else, assignments, strings, bulk
// functions). Every function the parsers here define is pure, so calling each over a whole
// batch before the next gives the values of calling them set after set.
std::optional<BatchProgram> translate(const mu::ParserByteCode& code, const double* variables, std::size_t variable_count,
                                      std::size_t results) {
  BatchProgram program;
  std::size_t top = 0;
  const mu::SToken* tokens = code.GetBase();
  for (std::size_t k = 0; k < code.GetSize() && tokens[k].Cmd != mu::cmEND; ++k) {
    const mu::SToken& token = tokens[k];
    Instruction in;
    in.code = token.Cmd;
    std::size_t pops = 0;  // every instruction then pushes one value
    switch (token.Cmd) {
      case mu::cmVAL:
        in.offset = token.Val.data2;
        break;
      case mu::cmVAR:
      case mu::cmVARMUL:
      case mu::cmVARPOW2:
      case mu::cmVARPOW3:
      case mu::cmVARPOW4:
        if (token.Val.ptr < variables || token.Val.ptr >= variables + variable_count) return std::nullopt;
        in.variable = static_cast<std::size_t>(token.Val.ptr - variables);
        in.factor = token.Val.data;
        in.offset = token.Val.data2;
        break;
      case mu::cmLE:
      case mu::cmGE:
      case mu::cmNEQ:
      case mu::cmEQ:
      case mu::cmLT:
      case mu::cmGT:
      case mu::cmADD:
      case mu::cmSUB:
      case mu::cmMUL:
      case mu::cmDIV:
      case mu::cmPOW:
      case mu::cmLAND:
      case mu::cmLOR:
        pops = 2;
        break;
      case mu::cmFUNC:
        in.trig = trig_of(token);
        if (in.trig != Trig::none && !program.instructions.empty() && program.instructions.back().code == mu::cmVAR &&
            program.instructions.back().trig == Trig::none) {
          // sin(variable) or cos(variable): the load of the variable becomes it (pops one, pushes one).
          program.instructions.back().trig = in.trig;
          continue;
        }
        if (token.Fun.argc > 3) return std::nullopt;
        in.argc = token.Fun.argc;
        in.function = token.Fun.cb;
        pops = static_cast<std::size_t>(std::abs(token.Fun.argc));
        if (token.Fun.argc < 0) program.widest = std::max(program.widest, pops);
        break;
      default:
        return std::nullopt;
    }
    if (top < pops) return std::nullopt;
    top = top - pops + 1;
    program.depth = std::max(program.depth, top);
    program.instructions.push_back(in);
  }
  if (top != results) return std::nullopt;
  return program;
}

template <class Operation>
void combine(double* a, const double* b, std::size_t count, Operation operation) {
  for (std::size_t j = 0; j < count; ++j) a[j] = operation(a[j], b[j]);
}

}  // namespace

struct CompiledExpressions::Parser {
  mu::Parser parser;
  std::optional<BatchProgram> batch;
  std::vector<double> stack;      // batch_size values per level
  std::vector<double> arguments;  // of one call of a function of any number of them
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
  p.DefineFun("sin", sin_of);
  p.DefineFun("cos", cos_of);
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
    parser_->batch = translate(parser_->parser.GetByteCode(), variables_.data(), variables_.size(), count_);
  } catch (const mu::Parser::exception_type& e) {
    rethrow(e);
  }
  columns_.assign(variables_.size() * batch_size, 0.0);
  if (parser_->batch) {
    parser_->stack.assign(parser_->batch->depth * batch_size, 0.0);
    parser_->arguments.assign(parser_->batch->widest, 0.0);
  }
}

CompiledExpressions::~CompiledExpressions() = default;

void CompiledExpressions::evaluate(std::span<double> results) {
  int n = 0;
  const double* values = parser_->parser.Eval(n);
  for (std::size_t k = 0; k < count_; ++k) results[k] = values[k];
}

void CompiledExpressions::evaluate_batch(std::size_t count, double* results) {
  Parser& p = *parser_;
  if (!p.batch) {
    for (std::size_t j = 0; j < count; ++j) {
      for (std::size_t k = 0; k < variables_.size(); ++k) variables_[k] = columns_[k * batch_size + j];
      evaluate({results + j * count_, count_});
    }
    return;
  }
  // The operations of muparser's ParseCmdCodeBulk, instruction by instruction, each over the
  // batch. Built for a target with FMA, a * b + c here could be fused and then differ from the
  // library's: CompiledExpressions.BatchGivesTheSameDoublesAsOneByOne would tell.
  std::size_t top = 0;
  auto level = [&](std::size_t k) { return p.stack.data() + k * batch_size; };
  for (const Instruction& in : p.batch->instructions) {
    const double* v = columns_.data() + in.variable * batch_size;
    double* a = top >= 2 ? level(top - 2) : nullptr;  // the operands of a binary operation
    double* b = top >= 1 ? level(top - 1) : nullptr;
    switch (in.code) {
      case mu::cmVAL: std::fill_n(level(top++), count, in.offset); break;
      case mu::cmVAR:
        if (in.trig == Trig::none) {
          std::copy_n(v, count, level(top++));
        } else {
          (in.trig == Trig::sin ? trig::sin_many : trig::cos_many)(v, count, level(top++));
        }
        break;
      case mu::cmVARMUL: {
        double* s = level(top++);
        for (std::size_t j = 0; j < count; ++j) s[j] = v[j] * in.factor + in.offset;
        break;
      }
      case mu::cmVARPOW2: {
        double* s = level(top++);
        for (std::size_t j = 0; j < count; ++j) s[j] = v[j] * v[j];
        break;
      }
      case mu::cmVARPOW3: {
        double* s = level(top++);
        for (std::size_t j = 0; j < count; ++j) s[j] = v[j] * v[j] * v[j];
        break;
      }
      case mu::cmVARPOW4: {
        double* s = level(top++);
        for (std::size_t j = 0; j < count; ++j) s[j] = v[j] * v[j] * v[j] * v[j];
        break;
      }
      case mu::cmLE: combine(a, b, count, [](double x, double y) { return static_cast<double>(x <= y); }); --top; break;
      case mu::cmGE: combine(a, b, count, [](double x, double y) { return static_cast<double>(x >= y); }); --top; break;
      case mu::cmNEQ: combine(a, b, count, [](double x, double y) { return static_cast<double>(x != y); }); --top; break;
      case mu::cmEQ: combine(a, b, count, [](double x, double y) { return static_cast<double>(x == y); }); --top; break;
      case mu::cmLT: combine(a, b, count, [](double x, double y) { return static_cast<double>(x < y); }); --top; break;
      case mu::cmGT: combine(a, b, count, [](double x, double y) { return static_cast<double>(x > y); }); --top; break;
      case mu::cmADD: combine(a, b, count, [](double x, double y) { return x + y; }); --top; break;
      case mu::cmSUB: combine(a, b, count, [](double x, double y) { return x - y; }); --top; break;
      case mu::cmMUL: combine(a, b, count, [](double x, double y) { return x * y; }); --top; break;
      case mu::cmDIV: combine(a, b, count, [](double x, double y) { return x / y; }); --top; break;
      case mu::cmPOW: combine(a, b, count, [](double x, double y) { return mu::MathImpl<double>::Pow(x, y); }); --top; break;
      case mu::cmLAND: combine(a, b, count, [](double x, double y) { return static_cast<double>(x && y); }); --top; break;
      case mu::cmLOR: combine(a, b, count, [](double x, double y) { return static_cast<double>(x || y); }); --top; break;
      case mu::cmFUNC:
        if (in.argc == 0) {
          double* s = level(top++);
          for (std::size_t j = 0; j < count; ++j) s[j] = in.function.call_fun<0>();
        } else if (in.trig != Trig::none) {
          (in.trig == Trig::sin ? trig::sin_many : trig::cos_many)(b, count, b);
        } else if (in.argc == 1) {
          for (std::size_t j = 0; j < count; ++j) b[j] = in.function.call_fun<1>(b[j]);
        } else if (in.argc == 2) {
          for (std::size_t j = 0; j < count; ++j) a[j] = in.function.call_fun<2>(a[j], b[j]);
          --top;
        } else if (in.argc == 3) {
          double* first = level(top - 3);
          for (std::size_t j = 0; j < count; ++j) first[j] = in.function.call_fun<3>(first[j], a[j], b[j]);
          top -= 2;
        } else {
          const auto n = static_cast<std::size_t>(-in.argc);
          top -= n - 1;
          for (std::size_t j = 0; j < count; ++j) {
            for (std::size_t i = 0; i < n; ++i) p.arguments[i] = level(top - 1 + i)[j];
            level(top - 1)[j] = in.function.call_multfun(p.arguments.data(), -in.argc);
          }
        }
        break;
      default: break;  // translate() let no other instruction through
    }
  }
  for (std::size_t e = 0; e < count_; ++e) {
    const double* s = level(e);
    for (std::size_t j = 0; j < count; ++j) results[j * count_ + e] = s[j];
  }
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
  return ExpressionEvaluator().evaluate(expression, values, random);
}

// One parser with rand and one without, each given back at every evaluation the constants of
// a parser built afresh (muparser's own and pi), then the evaluation's.
struct ExpressionEvaluator::Parsers {
  mu::Parser plain, with_rand;
  std::map<std::string, double> fresh_constants;
  RandomStream* random = nullptr;  // with_rand's, for this evaluation
  Parsers() {
    add_functions(plain);
    add_functions(with_rand);
    with_rand.DefineFunUserData("rand", rand_from, &random, false);
    fresh_constants = plain.GetConst();
  }
  static double rand_from(void* slot, double a, double b) { return rand_between(*static_cast<RandomStream**>(slot), a, b); }
};

ExpressionEvaluator::ExpressionEvaluator() : parsers_(std::make_unique<Parsers>()) {}
ExpressionEvaluator::~ExpressionEvaluator() = default;

double ExpressionEvaluator::evaluate(const std::string& expression, const NamedValues& values, RandomStream* random) {
  mu::Parser& p = random ? parsers_->with_rand : parsers_->plain;
  parsers_->random = random;
  try {
    p.ClearConst();
    for (const auto& [name, value] : parsers_->fresh_constants) p.DefineConst(name, value);
    for (const auto& [name, value] : values) p.DefineConst(name, value);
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
