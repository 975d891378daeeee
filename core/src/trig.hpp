// Sines and cosines for the expressions: the same double for a value whether it is taken
// alone or among many, wherever it is among them, so that an agent integrated in a batch ends
// where it would alone, whatever the thread count. On x86-64 with AVX2 they are glibc's vector
// functions (libmvec, within 4 ulp), four values at a time and about eight times faster than
// one sincos() per value; elsewhere the C library's sin and cos.
#pragma once

#include <cstddef>

namespace ascari::trig {

void sin_many(const double* x, std::size_t n, double* sines);
void cos_many(const double* x, std::size_t n, double* cosines);
void sin_cos_many(const double* x, std::size_t n, double* sines, double* cosines);
double sin(double x);
double cos(double x);

}  // namespace ascari::trig
