#pragma once

#include <cstddef>
#include <cstdint>

namespace ltlens::learn {

// The arithmetic of the exact solvers' inner loops (the soft backup's log-sum-exp, policies and
// their probabilities). Vectorised: on a CPU with AVX2 and FMA (checked at run time), four
// doubles at once with a polynomial exp and log of about 1 ulp (docs/performance.md gives the
// error measured against the scalar path); elsewhere Eigen's packet math. Scalar: std::exp and
// std::log one entry at a time, the reference the other path is measured against.
enum class Kernels : std::uint8_t { Vectorised, Scalar };

// What Kernels::Vectorised runs on this CPU: "avx2" or "eigen".
const char* vectorisedKernelName();

// Row-wise log-sum-exp of a column-major matrix (rows x columns, rows contiguous per column):
//   lse[s] = m + tau log sum_a exp((q[s,a] - m) / tau),  m = max_a q[s,a].
// `scratch` holds `rows` doubles of the caller's.
void logSumExpRows(const double* q, std::ptrdiff_t rows, int columns, double tau, double* lse,
                   double* scratch, Kernels kernels);

// The same with each column at its own address: column a is columns[a][0..rows). A product can
// then point into its own arrays instead of assembling Q.
void logSumExpColumns(const double* const* columns, int count, std::ptrdiff_t rows, double tau,
                      double* lse, double* scratch, Kernels kernels);

// out[i] = exp(x[i]) for n values (out may equal x). Arguments below -708 give exp(-708)
// (about 3e-308) instead of a subnormal or zero on the vectorised path.
void expArray(const double* x, double* out, std::ptrdiff_t n, Kernels kernels);

} // namespace ltlens::learn
