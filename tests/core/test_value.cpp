#include <ascari/value.hpp>

#include <gtest/gtest.h>

using ascari::Value;

namespace {
Value scalar(const std::string& text, std::optional<double> number = std::nullopt) {
  return Value(Value::Scalar{text, number.has_value(), number.value_or(0.0), {}}, "w.yaml:3:7");
}
}  // namespace

TEST(Value, ConvertsScalarsByRequestedType) {
  EXPECT_DOUBLE_EQ(scalar("2.5", 2.5).as<double>(), 2.5);
  EXPECT_EQ(scalar("7", 7).as<int>(), 7);
  EXPECT_TRUE(scalar("true").as<bool>());
  EXPECT_FALSE(scalar("0", 0).as<bool>());
  EXPECT_EQ(scalar("fast").as<std::string>(), "fast");
}

TEST(Value, WrongTypeNamesTheLocation) {
  try {
    scalar("fast").as<double>();
    FAIL();
  } catch (const ascari::ParameterError& e) {
    EXPECT_STREQ(e.what(), "w.yaml:3:7: expected a number, got 'fast'");
  }
  EXPECT_THROW(scalar("2.5", 2.5).as<int>(), ascari::ParameterError);
  EXPECT_THROW(scalar("-1", -1).as<unsigned>(), ascari::ParameterError);
}

TEST(Value, ListsAndArrays) {
  const Value list(Value::List{scalar("1", 1), scalar("2", 2)}, "w.yaml:1:1");
  EXPECT_EQ((list.as<std::vector<double>>()), (std::vector<double>{1, 2}));
  EXPECT_EQ((list.as<std::array<int, 2>>()), (std::array<int, 2>{1, 2}));
  try {
    list.as<std::array<double, 3>>();
    FAIL();
  } catch (const ascari::ParameterError& e) {
    EXPECT_STREQ(e.what(), "w.yaml:1:1: expected a list of 3 items, got 2");
  }
}

TEST(Parameters, RequiredAndDefaulted) {
  const ascari::Parameters p(Value(Value::Map{{"k", scalar("3", 3)}}, "w.yaml:5:5"), "agent 'a'");
  EXPECT_EQ(p.get<double>("k"), 3.0);
  EXPECT_EQ(p.get("missing", 1.5), 1.5);
  EXPECT_TRUE(p.contains("k"));
  EXPECT_EQ(p.keys(), std::vector<std::string>{"k"});
  try {
    p.get<double>("goal");
    FAIL();
  } catch (const ascari::ParameterError& e) {
    EXPECT_STREQ(e.what(), "w.yaml:5:5: agent 'a': missing parameter 'goal'");
  }
}

TEST(Value, NumbersPrintShortestExact) {
  EXPECT_EQ(Value::format_number(0.001), "0.001");
  EXPECT_EQ(Value::format_number(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(Value::number(3).as_string(), "3");
}
