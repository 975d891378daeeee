// Sines and cosines for the expressions: the same double for a value whether it is taken
// alone or among many, wherever it is among them, so that an agent integrated in a batch ends
// where it would alone, whatever the thread count. On x86-64 with AVX2 they are glibc's vector
// functions (libmvec, within 4 units in the last place of the C library's), four values per
// call, about 3 ns per value over a batch against about 20 for the C library's sin or cos; they
// may then differ in the last bits from a machine without AVX2, where they are the C library's.
// One value at a time they are no faster than the C library's when the next computation waits
// for the result (docs/performance.md): a batch is what they are for.
#pragma once

#include <cmath>
#include <cstddef>

#if defined(__x86_64__) && defined(__GLIBC__)
#include <immintrin.h>
#define ASCARI_TRIG_LIBMVEC 1
// libmvec's AVX2 variants, by glibc's vector ABI names (`-lm` brings them in).
extern "C" __m256d _ZGVdN4v_sin(__m256d);
extern "C" __m256d _ZGVdN4v_cos(__m256d);
#endif

namespace ascari::trig {

namespace detail {

#if ASCARI_TRIG_LIBMVEC
inline bool vector_functions() {
  static const bool avx2 = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") != 0;
  }();
  return avx2;
}

using Vector = __m256d (*)(__m256d);

// Function over x[0, n) into out, four at a time; the last few with zeros in the other lanes,
// so that every value goes through the same function wherever it is. Those are gathered in
// registers: values stored one by one and loaded as four stall the core, and masked stores are
// slow on AMD's cores.
template <Vector Function>
[[gnu::target("avx2")]] inline void four_at_a_time(const double* x, std::size_t n, double* out) {
  std::size_t j = 0;
  for (; j + 4 <= n; j += 4) _mm256_storeu_pd(out + j, Function(_mm256_loadu_pd(x + j)));
  const std::size_t left = n - j;
  if (left == 0) return;
  alignas(32) double result[4];
  _mm256_store_pd(result, Function(_mm256_set_pd(0, left > 2 ? x[j + 2] : 0, left > 1 ? x[j + 1] : 0, x[j])));
  for (std::size_t k = 0; k < left; ++k) out[j + k] = result[k];
}

// One value, in registers.
template <Vector Function>
[[gnu::target("avx2")]] inline double one(double x) {
  return _mm256_cvtsd_f64(Function(_mm256_set_pd(0, 0, 0, x)));
}

#endif

}  // namespace detail

inline void sin_many(const double* x, std::size_t n, double* sines) {
#if ASCARI_TRIG_LIBMVEC
  if (detail::vector_functions()) return detail::four_at_a_time<_ZGVdN4v_sin>(x, n, sines);
#endif
  for (std::size_t j = 0; j < n; ++j) sines[j] = std::sin(x[j]);
}

inline void cos_many(const double* x, std::size_t n, double* cosines) {
#if ASCARI_TRIG_LIBMVEC
  if (detail::vector_functions()) return detail::four_at_a_time<_ZGVdN4v_cos>(x, n, cosines);
#endif
  for (std::size_t j = 0; j < n; ++j) cosines[j] = std::cos(x[j]);
}

inline double sin(double x) {
#if ASCARI_TRIG_LIBMVEC
  if (detail::vector_functions()) return detail::one<_ZGVdN4v_sin>(x);
#endif
  return std::sin(x);
}

inline double cos(double x) {
#if ASCARI_TRIG_LIBMVEC
  if (detail::vector_functions()) return detail::one<_ZGVdN4v_cos>(x);
#endif
  return std::cos(x);
}

}  // namespace ascari::trig
