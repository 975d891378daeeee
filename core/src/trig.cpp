#include "trig.hpp"

#include <algorithm>
#include <cmath>

#if defined(__x86_64__) && defined(__GLIBC__)
#include <immintrin.h>
#define ASCARI_VECTOR_TRIG 1
// libmvec's AVX2 variants (glibc's vector ABI names), which `-lm` brings in.
extern "C" __m256d _ZGVdN4v_sin(__m256d);
extern "C" __m256d _ZGVdN4v_cos(__m256d);
#endif

namespace ascari::trig {

namespace {

#if ASCARI_VECTOR_TRIG
const bool vector_trig = __builtin_cpu_supports("avx2");

// Four at a time; the last few padded to four, so that every value goes through the same
// function wherever it is.
template <class... Outputs>
[[gnu::target("avx2")]] void four_at_a_time(const double* x, std::size_t n, Outputs... out) {
  std::size_t j = 0;
  for (; j + 4 <= n; j += 4) {
    const __m256d v = _mm256_loadu_pd(x + j);
    (_mm256_storeu_pd(out.values + j, out.function(v)), ...);
  }
  if (j == n) return;
  double padded[4] = {0, 0, 0, 0}, result[4];
  std::copy(x + j, x + n, padded);
  const __m256d v = _mm256_loadu_pd(padded);
  ((_mm256_storeu_pd(result, out.function(v)), std::copy(result, result + (n - j), out.values + j)), ...);
}

struct Output {
  __m256d (*function)(__m256d);
  double* values;
};
#endif

}  // namespace

void sin_many(const double* x, std::size_t n, double* sines) {
#if ASCARI_VECTOR_TRIG
  if (vector_trig) return four_at_a_time(x, n, Output{_ZGVdN4v_sin, sines});
#endif
  for (std::size_t j = 0; j < n; ++j) sines[j] = std::sin(x[j]);
}

void cos_many(const double* x, std::size_t n, double* cosines) {
#if ASCARI_VECTOR_TRIG
  if (vector_trig) return four_at_a_time(x, n, Output{_ZGVdN4v_cos, cosines});
#endif
  for (std::size_t j = 0; j < n; ++j) cosines[j] = std::cos(x[j]);
}

void sin_cos_many(const double* x, std::size_t n, double* sines, double* cosines) {
#if ASCARI_VECTOR_TRIG
  if (vector_trig) return four_at_a_time(x, n, Output{_ZGVdN4v_sin, sines}, Output{_ZGVdN4v_cos, cosines});
#endif
  // glibc's sincos() gives the doubles of sin() and cos(), in about two thirds of the time.
  for (std::size_t j = 0; j < n; ++j) ::sincos(x[j], &sines[j], &cosines[j]);
}

double sin(double x) {
  double s;
  sin_many(&x, 1, &s);
  return s;
}

double cos(double x) {
  double c;
  cos_many(&x, 1, &c);
  return c;
}

}  // namespace ascari::trig
