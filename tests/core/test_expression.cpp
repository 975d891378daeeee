#include "expression.hpp"
#include "random.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

using namespace ascari;

TEST(CompiledExpressions, EvaluatesSeveralAtOnceOverBoundVariables) {
  CompiledExpressions e({"v*cos(theta)", "v*sin(theta)", "w"}, {"theta", "v", "w"}, {});
  auto vars = e.variables();
  vars[0] = 0.5;
  vars[1] = 2.0;
  vars[2] = -1.0;
  double out[3];
  e.evaluate(out);
  EXPECT_DOUBLE_EQ(out[0], 2.0 * std::cos(0.5));
  EXPECT_DOUBLE_EQ(out[1], 2.0 * std::sin(0.5));
  EXPECT_DOUBLE_EQ(out[2], -1.0);
  vars[1] = 0.0;
  e.evaluate(out);
  EXPECT_EQ(out[0], 0.0);
}

TEST(CompiledExpressions, ConstantsAndExtraFunctions) {
  CompiledExpressions e({"k*atan2(y, 1) + hypot(3, 4) + wrap(2.5*pi)"}, {"y"}, {{"k", 2.0}});
  e.variables()[0] = 1.0;
  double out[1];
  e.evaluate(out);
  EXPECT_NEAR(out[0], 2.0 * std::atan2(1.0, 1.0) + 5.0 + 0.5 * M_PI, 1e-12);
}

TEST(CheckExpression, ReportsThePositionOfTheBadToken) {
  try {
    check_expression("v*cos(thta)", {"v", "theta"}, {});
    FAIL();
  } catch (const ExpressionError& e) {
    EXPECT_EQ(e.position(), 6);
    EXPECT_NE(std::string(e.what()).find("thta"), std::string::npos) << e.what();
  }
  EXPECT_THROW(check_expression("v*", {"v"}, {}), ExpressionError);
  EXPECT_THROW(check_expression("1,2", {}, {}), ExpressionError);
  EXPECT_NO_THROW(check_expression("v^2 + t", {"v", "t"}, {}));
}

TEST(EvaluateExpression, RandDrawsFromTheGivenStream) {
  RandomStream a(7), b(7);
  const double x = evaluate_expression("rand(-1, 1)", {}, &a);
  EXPECT_EQ(x, evaluate_expression("rand(-1, 1)", {}, &b));
  EXPECT_GE(x, -1.0);
  EXPECT_LT(x, 1.0);
  EXPECT_NE(x, evaluate_expression("rand(-1, 1)", {}, &a));
  EXPECT_THROW(evaluate_expression("rand(0, 1)", {}, nullptr), ExpressionError);
}

// One evaluator for many expressions (the config loader's) gives what a parser built afresh
// for each gives: the same doubles, the same errors, no constant left from the one before, and
// rand from the stream of each evaluation.
TEST(ExpressionEvaluator, EvaluationAfterEvaluationAsIfEachWereTheFirst) {
  ExpressionEvaluator reused;
  const NamedValues with_i{{"i", 3}, {"N", 8}};
  for (const char* text : {"0.1*i/N", "_pi*i", "_e+pi", "wrap(7*i)", "hypot(i, N)"})
    EXPECT_EQ(reused.evaluate(text, with_i, nullptr), evaluate_expression(text, with_i, nullptr)) << text;
  auto error = [](auto&& evaluate) -> std::pair<std::string, int> {
    try {
      evaluate();
    } catch (const ExpressionError& e) {
      return {e.what(), e.position()};
    }
    return {"no error", -1};
  };
  // `i` was a constant of the evaluations above, not of this one.
  EXPECT_EQ(error([&] { reused.evaluate("2*i", {{"N", 8}}, nullptr); }),
            error([] { evaluate_expression("2*i", {{"N", 8}}, nullptr); }));
  EXPECT_NE(error([&] { reused.evaluate("2*i", {{"N", 8}}, nullptr); }).second, -1);
  RandomStream a(7), b(9), a_again(7), b_again(9);
  const double from_a = reused.evaluate("rand(0, 1)", {}, &a);
  const double from_b = reused.evaluate("rand(0, 1)", {}, &b);
  EXPECT_EQ(from_a, evaluate_expression("rand(0, 1)", {}, &a_again));
  EXPECT_EQ(from_b, evaluate_expression("rand(0, 1)", {}, &b_again));
  EXPECT_THROW(reused.evaluate("rand(0, 1)", {}, nullptr), ExpressionError);
  EXPECT_EQ(reused.evaluate("i + 1", {{"i", 41}}, nullptr), 42.0);
}

TEST(RandomStream, IsSpecifiedBitForBit) {
  // std::mt19937_64's 10000th output is fixed by the C++ standard; our mapping is ours.
  std::mt19937_64 reference(5489u);
  reference.discard(9999);
  EXPECT_EQ(reference(), 9981545732273789042ull);
  RandomStream s(5489u);
  EXPECT_EQ(s.uniform(), static_cast<double>(14514284786278117030ull >> 11) * 0x1.0p-53);
  EXPECT_NE(derive_seed(1, "agent/a"), derive_seed(1, "agent/b"));
  EXPECT_NE(derive_seed(1, "agent/a"), derive_seed(2, "agent/a"));
  EXPECT_EQ(derive_seed(1, "agent/a"), derive_seed(1, "agent/a"));
}

namespace {

// Values that exercise rounding, signs and zeros; the same for every run.
std::vector<double> test_values(std::size_t count, std::uint64_t seed) {
  RandomStream random(seed);
  std::vector<double> values;
  const double special[] = {0.0, -0.0, 1.0, -1.0, 0.5, 3.0, 1e-300, -7.25e12};
  for (std::size_t k = 0; k < count; ++k) values.push_back(k % 5 == 0 ? special[(k / 5) % 8] : random.uniform(-10, 10));
  return values;
}

// evaluate_batch() against evaluate() (muparser's own evaluation), bit for bit.
void expect_batch_as_one_by_one(const std::vector<std::string>& expressions, std::size_t count) {
  const std::vector<std::string> names = {"x", "y", "t"};
  CompiledExpressions one(expressions, names, {{"gain", 2.5}}), batch(expressions, names, {{"gain", 2.5}});
  const std::vector<double> inputs = test_values(names.size() * count, 11);
  std::vector<double> expected(count * expressions.size()), got(count * expressions.size());
  for (std::size_t j = 0; j < count; ++j) {
    for (std::size_t k = 0; k < names.size(); ++k) {
      one.variables()[k] = inputs[j * names.size() + k];
      batch.batch_column(k)[j] = inputs[j * names.size() + k];
    }
    one.evaluate({expected.data() + j * expressions.size(), expressions.size()});
  }
  batch.evaluate_batch(count, got.data());
  for (std::size_t r = 0; r < got.size(); ++r)
    EXPECT_EQ(std::memcmp(&got[r], &expected[r], sizeof(double)), 0)
        << expressions[r % expressions.size()] << " for set " << r / expressions.size() << ": " << got[r] << " vs " << expected[r];
}

}  // namespace

TEST(CompiledExpressions, BatchGivesTheSameDoublesAsOneByOne) {
  for (std::size_t count : {std::size_t{1}, std::size_t{37}, CompiledExpressions::batch_size}) {
    expect_batch_as_one_by_one({"y*cos(x)", "y*sin(x)", "t"}, count);
    // A variable's sine and cosine both taken (computed together), one of them alone, and of
    // what is not a variable.
    expect_batch_as_one_by_one({"sin(x)*cos(x) + cos(x)", "cos(y) - sin(2*t)", "sin(cos(x))"}, count);
    expect_batch_as_one_by_one({"2*x + 1", "x - 3*y", "x^2", "x^3", "x^4", "abs(x)^y", "x/y", "-x + gain*t", "3"}, count);
    expect_batch_as_one_by_one({"(x<y) + 2*(x>=y) + 4*(x==y) + 8*(x!=y) + 16*(x<=y) + 32*(x>y)", "(x > 0 && y < 0) || t == 0"}, count);
    expect_batch_as_one_by_one({"atan2(y, x)", "hypot(x, y)", "fmod(x, 3)", "wrap(10*x)", "floor(x) + ceil(y)"}, count);
    expect_batch_as_one_by_one({"min(x, y, 2)", "max(x, y)", "sum(x, y, t, 1)", "sqrt(abs(x)) * exp(y/10) + log(abs(t) + 1)"}, count);
    // If-then-else is run set by set: the same results all the same.
    expect_batch_as_one_by_one({"x > 0 ? y : -y", "t"}, count);
  }
}
