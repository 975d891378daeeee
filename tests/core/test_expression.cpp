#include "expression.hpp"
#include "random.hpp"

#include <gtest/gtest.h>

#include <cmath>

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
