#include "trig.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

using namespace ascari;

namespace {

// Within `ulps` units in the last place of the C library's result (near a zero of the
// function, of 2^-60: libmvec is accurate relative to the true value there, not to libm's).
::testing::AssertionResult close(double ours, double libm, double ulps) {
  const double ulp = std::max(std::nextafter(std::abs(libm), std::numeric_limits<double>::infinity()) - std::abs(libm), 0x1p-60);
  if (std::abs(ours - libm) <= ulps * ulp) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << ours << " vs " << libm << ": " << std::abs(ours - libm) / ulp << " ulp";
}

std::vector<double> samples() {
  std::vector<double> x = {0.0, -0.0, 1e-300, 0.5, -1.0, 3.141592653589793, 1e6, -1e9, 1e22, 1e300, -1e300};
  std::mt19937_64 random(7);
  for (double scale : {1.0, 10.0, 1e4}) {
    std::uniform_real_distribution<double> u(-scale, scale);
    for (int k = 0; k < 2000; ++k) x.push_back(u(random));
  }
  return x;
}

}  // namespace

TEST(Trig, SinesAndCosinesAreThoseOfTheCLibraryToAFewUlps) {
  for (double x : samples()) {
    EXPECT_TRUE(close(trig::sin(x), std::sin(x), 4)) << "sin(" << x << ")";
    EXPECT_TRUE(close(trig::cos(x), std::cos(x), 4)) << "cos(" << x << ")";
  }
  for (double x : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()}) {
    EXPECT_TRUE(std::isnan(trig::sin(x))) << x;
    EXPECT_TRUE(std::isnan(trig::cos(x))) << x;
  }
}

// What makes a batch of agents end where each would alone: a value's sine does not depend
// on how many are taken with it, nor on where it is among them.
TEST(Trig, AValueGivesTheSameDoublesAloneAndAnywhereAmongOthers) {
  const std::vector<double> x = samples();
  for (std::size_t n = 1; n <= 13; ++n) {
    for (std::size_t first = 0; first + n <= 200; first += n) {
      std::vector<double> s(n), c(n);
      trig::sin_many(&x[first], n, s.data());
      trig::cos_many(&x[first], n, c.data());
      for (std::size_t j = 0; j < n; ++j) {
        ASSERT_EQ(std::bit_cast<std::uint64_t>(s[j]), std::bit_cast<std::uint64_t>(trig::sin(x[first + j]))) << x[first + j] << " of " << n;
        ASSERT_EQ(std::bit_cast<std::uint64_t>(c[j]), std::bit_cast<std::uint64_t>(trig::cos(x[first + j]))) << x[first + j] << " of " << n;
      }
    }
  }
}
