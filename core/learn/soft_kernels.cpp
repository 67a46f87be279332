#include "soft_kernels.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define LTLENS_X86_KERNELS 1
#include <immintrin.h>
#endif

namespace ltlens::learn {

namespace {

// The portable vectorised path: Eigen's packet math at whatever width the build targets.
void logSumExpColumnsEigen(const double* const* q, std::ptrdiff_t rows, int columns, double tau,
                           double* lse, double* scratch)
{
    using Column = Eigen::Map<const Eigen::ArrayXd>;
    Eigen::Map<Eigen::ArrayXd> m(lse, rows), sum(scratch, rows);
    m = Column(q[0], rows);
    for (int a = 1; a < columns; ++a)
        m = m.max(Column(q[a], rows));
    sum.setZero();
    for (int a = 0; a < columns; ++a)
        sum += ((Column(q[a], rows) - m) / tau).exp();
    m += tau * sum.log();
}

void logSumExpColumnsScalar(const double* const* q, std::ptrdiff_t rows, int columns, double tau,
                            double* lse)
{
    for (std::ptrdiff_t s = 0; s < rows; ++s) {
        double m = q[0][s];
        for (int a = 1; a < columns; ++a)
            m = std::max(m, q[a][s]);
        double sum = 0.0;
        for (int a = 0; a < columns; ++a)
            sum += std::exp((q[a][s] - m) / tau);
        lse[s] = m + tau * std::log(sum);
    }
}

#ifdef LTLENS_X86_KERNELS

bool cpuHasAvx2()
{
    static const bool has = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    return has;
}

// exp on four doubles: x = n ln2 + r with |r| <= ln2/2, exp(r) by its Taylor polynomial of
// degree 13 (truncation below 1e-17 relative), 2^n written into the exponent bits. No division,
// unlike Eigen's rational approximation. For r = 0 every term but the first vanishes, so
// exp(0) is exactly 1.
__attribute__((target("avx2,fma"))) inline __m256d exp4(__m256d x)
{
    x = _mm256_min_pd(_mm256_max_pd(x, _mm256_set1_pd(-708.0)), _mm256_set1_pd(709.0));
    const __m256d shifter = _mm256_set1_pd(0x1.8p52); // its ulp is 1: adding rounds to integers
    const __m256d t = _mm256_fmadd_pd(x, _mm256_set1_pd(1.4426950408889634074), shifter);
    const __m256d n = _mm256_sub_pd(t, shifter);
    // ln 2 in two parts; the high part has 21 trailing zero bits, so n * hi is exact.
    __m256d r = _mm256_fnmadd_pd(n, _mm256_set1_pd(6.93147180369123816490e-01), x);
    r = _mm256_fnmadd_pd(n, _mm256_set1_pd(1.90821492927058770002e-10), r);
    // Estrin's scheme: four dependent steps instead of Horner's fourteen, so that the four
    // columns' exps in flight are not waiting on each other's latency.
    const auto c = [](double v) { return _mm256_set1_pd(v); };
    const __m256d r2 = _mm256_mul_pd(r, r);
    const __m256d r4 = _mm256_mul_pd(r2, r2);
    const __m256d r8 = _mm256_mul_pd(r4, r4);
    const __m256d q0 = _mm256_fmadd_pd(r, c(1.0), c(1.0));
    const __m256d q1 = _mm256_fmadd_pd(r, c(1.0 / 6.0), c(0.5));
    const __m256d q2 = _mm256_fmadd_pd(r, c(1.0 / 120.0), c(1.0 / 24.0));
    const __m256d q3 = _mm256_fmadd_pd(r, c(1.0 / 5040.0), c(1.0 / 720.0));
    const __m256d q4 = _mm256_fmadd_pd(r, c(1.0 / 362880.0), c(1.0 / 40320.0));
    const __m256d q5 = _mm256_fmadd_pd(r, c(1.0 / 39916800.0), c(1.0 / 3628800.0));
    const __m256d q6 = _mm256_fmadd_pd(r, c(1.0 / 6227020800.0), c(1.0 / 479001600.0));
    const __m256d s0 = _mm256_fmadd_pd(q1, r2, q0);
    const __m256d s1 = _mm256_fmadd_pd(q3, r2, q2);
    const __m256d s2 = _mm256_fmadd_pd(q5, r2, q4);
    const __m256d t0 = _mm256_fmadd_pd(s1, r4, s0);
    const __m256d t1 = _mm256_fmadd_pd(q6, r4, s2);
    const __m256d p = _mm256_fmadd_pd(t1, r8, t0);
    const __m256i bits = _mm256_sub_epi64(_mm256_castpd_si256(t), _mm256_castpd_si256(shifter));
    const __m256i scale = _mm256_slli_epi64(_mm256_add_epi64(bits, _mm256_set1_epi64x(1023)), 52);
    return _mm256_mul_pd(p, _mm256_castsi256_pd(scale));
}

// log on four positive normal doubles: x = 2^e m with m in [sqrt(1/2), sqrt(2)], and
// log m = 2 atanh(s), s = (m - 1) / (m + 1), |s| <= 0.172, by its series to s^23.
__attribute__((target("avx2,fma"))) inline __m256d log4(__m256d x)
{
    const __m256i bits = _mm256_castpd_si256(x);
    const __m256i mantissaMask = _mm256_set1_epi64x(0x000FFFFFFFFFFFFFLL);
    const __m256i one = _mm256_castpd_si256(_mm256_set1_pd(1.0));
    __m256d m = _mm256_castsi256_pd(_mm256_or_si256(_mm256_and_si256(bits, mantissaMask), one));
    // The biased exponent as a double: its 11 bits placed under 2^52's exponent.
    const __m256d two52 = _mm256_set1_pd(0x1p52);
    const __m256i biased = _mm256_srli_epi64(bits, 52);
    __m256d e = _mm256_sub_pd(
        _mm256_castsi256_pd(_mm256_or_si256(biased, _mm256_castpd_si256(two52))), two52);
    e = _mm256_sub_pd(e, _mm256_set1_pd(1023.0));
    const __m256d big = _mm256_cmp_pd(m, _mm256_set1_pd(1.4142135623730951), _CMP_GT_OQ);
    m = _mm256_blendv_pd(m, _mm256_mul_pd(m, _mm256_set1_pd(0.5)), big);
    e = _mm256_blendv_pd(e, _mm256_add_pd(e, _mm256_set1_pd(1.0)), big);
    const __m256d s =
        _mm256_div_pd(_mm256_sub_pd(m, _mm256_set1_pd(1.0)), _mm256_add_pd(m, _mm256_set1_pd(1.0)));
    const __m256d s2 = _mm256_mul_pd(s, s);
    // sum_k u^k / (2k + 1) for k = 0..11, u = s^2, by Estrin's scheme.
    const auto c = [](double v) { return _mm256_set1_pd(v); };
    const __m256d u = s2;
    const __m256d u2 = _mm256_mul_pd(u, u);
    const __m256d u4 = _mm256_mul_pd(u2, u2);
    const __m256d u8 = _mm256_mul_pd(u4, u4);
    const __m256d a0 = _mm256_fmadd_pd(u, c(1.0 / 3.0), c(1.0));
    const __m256d a1 = _mm256_fmadd_pd(u, c(1.0 / 7.0), c(1.0 / 5.0));
    const __m256d a2 = _mm256_fmadd_pd(u, c(1.0 / 11.0), c(1.0 / 9.0));
    const __m256d a3 = _mm256_fmadd_pd(u, c(1.0 / 15.0), c(1.0 / 13.0));
    const __m256d a4 = _mm256_fmadd_pd(u, c(1.0 / 19.0), c(1.0 / 17.0));
    const __m256d a5 = _mm256_fmadd_pd(u, c(1.0 / 23.0), c(1.0 / 21.0));
    const __m256d b0 = _mm256_fmadd_pd(a1, u2, a0);
    const __m256d b1 = _mm256_fmadd_pd(a3, u2, a2);
    const __m256d b2 = _mm256_fmadd_pd(a5, u2, a4);
    const __m256d p = _mm256_fmadd_pd(b2, u8, _mm256_fmadd_pd(b1, u4, b0));
    const __m256d logM = _mm256_mul_pd(_mm256_add_pd(s, s), p);
    // e ln 2 in two parts, the small one added first.
    const __m256d low = _mm256_fmadd_pd(e, _mm256_set1_pd(1.90821492927058770002e-10), logM);
    return _mm256_fmadd_pd(e, _mm256_set1_pd(6.93147180369123816490e-01), low);
}

// Rows s..s+3 of column a, or the `valid` first ones with the rest 0.
__attribute__((target("avx2,fma"))) inline __m256d loadRows(const double* p, __m256i mask,
                                                            int valid)
{
    return valid == 4 ? _mm256_loadu_pd(p) : _mm256_maskload_pd(p, mask);
}

__attribute__((target("avx2,fma"))) void logSumExpColumnsAvx2(const double* const* q,
                                                              std::ptrdiff_t rows, int columns,
                                                              double tau, double* lse)
{
    const __m256d invTau = _mm256_set1_pd(1.0 / tau);
    const __m256d tauV = _mm256_set1_pd(tau);
    for (std::ptrdiff_t s = 0; s < rows; s += 4) {
        const int valid = static_cast<int>(std::min<std::ptrdiff_t>(4, rows - s));
        const __m256i mask = _mm256_setr_epi64x(valid > 0 ? -1 : 0, valid > 1 ? -1 : 0,
                                                valid > 2 ? -1 : 0, valid > 3 ? -1 : 0);
        __m256d m = loadRows(q[0] + s, mask, valid);
        for (int a = 1; a < columns; ++a)
            m = _mm256_max_pd(m, loadRows(q[a] + s, mask, valid));
        // Where every entry is the row's maximum or lies over 40 temperatures below it, the sum is
        // the count of maxima: exp(0) is exactly 1 here, and a term below e^-40 does not change a
        // sum of at least 1 in double precision. Rows of equal Q values are common (states from
        // which the goal is out of reach), and this skips their exp.
        int trivial = 0xF;
        __m256d count = _mm256_setzero_pd();
        for (int a = 0; a < columns && trivial == 0xF; ++a) {
            const __m256d z =
                _mm256_mul_pd(_mm256_sub_pd(loadRows(q[a] + s, mask, valid), m), invTau);
            const __m256d isMax = _mm256_cmp_pd(z, _mm256_setzero_pd(), _CMP_EQ_OQ);
            const __m256d isTiny = _mm256_cmp_pd(z, _mm256_set1_pd(-40.0), _CMP_LT_OQ);
            trivial &= _mm256_movemask_pd(_mm256_or_pd(isMax, isTiny));
            count = _mm256_add_pd(count, _mm256_and_pd(isMax, _mm256_set1_pd(1.0)));
        }
        __m256d sum = count;
        if (trivial != 0xF) {
            sum = _mm256_setzero_pd();
            for (int a = 0; a < columns; ++a) {
                const __m256d z =
                    _mm256_mul_pd(_mm256_sub_pd(loadRows(q[a] + s, mask, valid), m), invTau);
                sum = _mm256_add_pd(sum, exp4(z));
            }
        }
        const __m256d out = _mm256_fmadd_pd(tauV, log4(sum), m);
        if (valid == 4)
            _mm256_storeu_pd(lse + s, out);
        else
            _mm256_maskstore_pd(lse + s, mask, out);
    }
}

__attribute__((target("avx2,fma"))) void expArrayAvx2(const double* x, double* out,
                                                      std::ptrdiff_t n)
{
    for (std::ptrdiff_t i = 0; i < n; i += 4) {
        const int valid = static_cast<int>(std::min<std::ptrdiff_t>(4, n - i));
        const __m256i mask = _mm256_setr_epi64x(valid > 0 ? -1 : 0, valid > 1 ? -1 : 0,
                                                valid > 2 ? -1 : 0, valid > 3 ? -1 : 0);
        const __m256d e = exp4(loadRows(x + i, mask, valid));
        if (valid == 4)
            _mm256_storeu_pd(out + i, e);
        else
            _mm256_maskstore_pd(out + i, mask, e);
    }
}

#endif

} // namespace

const char* vectorisedKernelName()
{
#ifdef LTLENS_X86_KERNELS
    if (cpuHasAvx2())
        return "avx2";
#endif
    return "eigen";
}

void logSumExpColumns(const double* const* columns, int count, std::ptrdiff_t rows, double tau,
                      double* lse, double* scratch, Kernels kernels)
{
    if (kernels == Kernels::Scalar)
        return logSumExpColumnsScalar(columns, rows, count, tau, lse);
#ifdef LTLENS_X86_KERNELS
    if (cpuHasAvx2())
        return logSumExpColumnsAvx2(columns, rows, count, tau, lse);
#endif
    logSumExpColumnsEigen(columns, rows, count, tau, lse, scratch);
}

void logSumExpRows(const double* q, std::ptrdiff_t rows, int columns, double tau, double* lse,
                   double* scratch, Kernels kernels)
{
    std::vector<const double*> pointers(static_cast<size_t>(columns));
    for (int a = 0; a < columns; ++a)
        pointers[static_cast<size_t>(a)] = q + a * rows;
    logSumExpColumns(pointers.data(), columns, rows, tau, lse, scratch, kernels);
}

void expArray(const double* x, double* out, std::ptrdiff_t n, Kernels kernels)
{
    if (kernels == Kernels::Scalar) {
        for (std::ptrdiff_t i = 0; i < n; ++i)
            out[i] = std::exp(x[i]);
        return;
    }
#ifdef LTLENS_X86_KERNELS
    if (cpuHasAvx2())
        return expArrayAvx2(x, out, n);
#endif
    Eigen::Map<Eigen::ArrayXd>(out, n) = Eigen::Map<const Eigen::ArrayXd>(x, n).exp();
}

} // namespace ltlens::learn
