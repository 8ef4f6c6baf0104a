// The fast kernel of the free-energy step (kernel=fast): the equations of free_energy.cpp with the
// four actions of the grid worlds in the four double lanes of AVX2. Every function that uses AVX2
// carries a target attribute instead of the file being compiled with -mavx2: inline functions and
// templates from headers instantiated here are then compiled for the baseline ISA, so the linker can
// never pick an AVX2 copy of them for code that runs on a CPU without AVX2. The dispatch
// (fast_kernel_available) asks the CPU at run time.
#include "subgoal/free_energy_fast.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string_view>
#include <utility>

#include "subgoal/thompson.hpp"

#if (defined(__x86_64__) || defined(__i386__)) && (defined(__GNUC__) || defined(__clang__))
#define SUBGOAL_HAS_FAST_KERNEL 1
#include <immintrin.h>
#else
#define SUBGOAL_HAS_FAST_KERNEL 0
#endif

namespace subgoal {

bool fast_kernel_switched_off() noexcept {
  const char* value = std::getenv("SUBGOAL_FAST_KERNEL");
  return value != nullptr && std::string_view(value) == "off";
}

static_assert(sizeof(ActionStats) == 4 * sizeof(double), "one ActionStats is one 4-lane vector {n, S1, S2, Q}");

#if SUBGOAL_HAS_FAST_KERNEL

namespace {

#define SUBGOAL_AVX2 __attribute__((target("avx2,fma")))
// Inlined into one body, the main and aggregation spaces' chains (divisions, ln, exp) interleave.
#define SUBGOAL_AVX2_INLINE __attribute__((target("avx2,fma"), always_inline)) inline

/// ln(3 / nu) of eq. 12 and pi_B's values and logs for (epsilon, 4 actions), kept per thread for
/// the last (nu, epsilon) as in free_energy.cpp.
struct Constants {
  double nu = std::numeric_limits<double>::quiet_NaN();
  double epsilon = std::numeric_limits<double>::quiet_NaN();
  double log_term = 0.0;
  double base = 0.0, log_base = 0.0;     // eps / 4 and its log
  double greedy[5] = {}, log_greedy[5];  // [g]: eps / 4 + (1 - eps) / g and its log
};

const Constants& constants(double nu, double epsilon) noexcept {
  thread_local Constants c;
  if (!(c.nu == nu)) {
    c.nu = nu;
    c.log_term = std::log(3.0 / nu);
  }
  if (!(c.epsilon == epsilon)) {
    c.epsilon = epsilon;
    c.base = epsilon / 4.0;
    c.log_base = std::log(c.base);
    for (int g = 1; g <= 4; ++g) {
      c.greedy[g] = c.base + (1.0 - epsilon) / g;
      c.log_greedy[g] = std::log(c.greedy[g]);
    }
  }
  return c;
}

SUBGOAL_AVX2 inline __m256d splat(double x) { return _mm256_set1_pd(x); }

/// The largest lane, in every lane.
SUBGOAL_AVX2 inline __m256d lanes_max(__m256d v) {
  const __m256d pairs = _mm256_max_pd(v, _mm256_permute_pd(v, 0b0101));
  return _mm256_max_pd(pairs, _mm256_permute2f128_pd(pairs, pairs, 0x01));
}

/// The sum of the lanes, (v0 + v1) + (v2 + v3), in every lane.
SUBGOAL_AVX2 inline __m256d lanes_sum(__m256d v) {
  const __m256d pairs = _mm256_add_pd(v, _mm256_permute_pd(v, 0b0101));
  return _mm256_add_pd(pairs, _mm256_permute2f128_pd(pairs, pairs, 0x01));
}

/// Lane a: the product of the other three lanes (no division).
SUBGOAL_AVX2 inline __m256d product_of_others(__m256d v) {
  const __m256d partner = _mm256_permute_pd(v, 0b0101);                  // v1 v0 v3 v2
  const __m256d pair = _mm256_mul_pd(v, partner);                        // v0v1 v0v1 v2v3 v2v3
  return _mm256_mul_pd(partner, _mm256_permute2f128_pd(pair, pair, 1));  // v1(v2v3) v0(v2v3) v3(v0v1) v2(v0v1)
}

/// c0 + c1 x in every lane.
SUBGOAL_AVX2 inline __m256d linear_term(__m256d x, double c0, double c1) {
  return _mm256_fmadd_pd(x, splat(c1), splat(c0));
}

// ln 2 split so that n * ln2_hi is exact for |n| < 2^11 (fdlibm's constants).
constexpr double ln2_hi = 6.93147180369123816490e-01;
constexpr double ln2_lo = 1.90821492927058770002e-10;

/// exp: x = n ln 2 + r with |r| <= ln 2 / 2, exp(r) by its Taylor polynomial of degree 13
/// (truncation below 1e-17 relative; Estrin's scheme), times 2^(n-1) * 2 (so that n = 1024 still builds a normal
/// power of two). Below -708 the result is flushed to 0, above 709.78 it is inf, NaN stays NaN.
SUBGOAL_AVX2_INLINE __m256d exp4(__m256d x) {
  const __m256d low = splat(-708.0), high = splat(709.782712893384);
  const __m256d xc = _mm256_min_pd(_mm256_max_pd(x, low), high);
  const __m256d n = _mm256_round_pd(_mm256_mul_pd(xc, splat(1.4426950408889634)), _MM_FROUND_TO_NEAREST_INT);
  __m256d r = _mm256_fnmadd_pd(n, splat(ln2_hi), xc);
  r = _mm256_fnmadd_pd(n, splat(ln2_lo), r);
  // exp(r) = sum_{k <= 13} r^k / k!, evaluated by Estrin's scheme (pairs, then powers r^2, r^4,
  // r^8), which shortens the dependency chain from 13 FMAs to 5 operations.
  const __m256d r2 = _mm256_mul_pd(r, r), r4 = _mm256_mul_pd(r2, r2), r8 = _mm256_mul_pd(r4, r4);
  const __m256d p01 = linear_term(r, 1.0, 1.0), p23 = linear_term(r, 1.0 / 2, 1.0 / 6),
                p45 = linear_term(r, 1.0 / 24, 1.0 / 120);
  const __m256d p67 = linear_term(r, 1.0 / 720, 1.0 / 5040), p89 = linear_term(r, 1.0 / 40320, 1.0 / 362880);
  const __m256d p1011 = linear_term(r, 1.0 / 3628800, 1.0 / 39916800),
                p1213 = linear_term(r, 1.0 / 479001600, 1.0 / 6227020800);
  const __m256d p03 = _mm256_fmadd_pd(p23, r2, p01), p47 = _mm256_fmadd_pd(p67, r2, p45);
  const __m256d p811 = _mm256_fmadd_pd(p1011, r2, p89);
  const __m256d p07 = _mm256_fmadd_pd(p47, r4, p03), p813 = _mm256_fmadd_pd(p1213, r4, p811);
  const __m256d p = _mm256_fmadd_pd(p813, r8, p07);
  const __m128i n32 = _mm256_cvtpd_epi32(n);
  const __m256i biased = _mm256_add_epi64(_mm256_cvtepi32_epi64(n32), _mm256_set1_epi64x(1022));
  const __m256d scale = _mm256_castsi256_pd(_mm256_slli_epi64(biased, 52));  // 2^(n-1)
  __m256d result = _mm256_mul_pd(_mm256_mul_pd(p, scale), splat(2.0));
  result = _mm256_blendv_pd(result, _mm256_setzero_pd(), _mm256_cmp_pd(x, low, _CMP_LT_OQ));
  result = _mm256_blendv_pd(result, splat(std::numeric_limits<double>::infinity()), _mm256_cmp_pd(x, high, _CMP_GT_OQ));
  return _mm256_blendv_pd(result, x, _mm256_cmp_pd(x, x, _CMP_UNORD_Q));  // NaN in, NaN out
}

/// ln: x = 2^e m with m in (sqrt(1/2), sqrt(2)], ln m = 2 atanh(s) with s = (m - 1) / (m + 1),
/// |s| <= 0.1716 (fdlibm's reduction and polynomial); subnormal x are scaled by 2^52 first. ln 0 = -inf, ln x = NaN for
/// x < 0 or NaN, ln inf = inf.
SUBGOAL_AVX2_INLINE __m256d log4(__m256d x) {
  const __m256d tiny = _mm256_cmp_pd(x, splat(std::numeric_limits<double>::min()), _CMP_LT_OQ);
  const __m256d xs = _mm256_blendv_pd(x, _mm256_mul_pd(x, splat(4503599627370496.0)), tiny);  // * 2^52
  const __m256i bits = _mm256_castpd_si256(xs);
  // The biased exponent as a double: (2^52 + E) - (2^52 + 1023), by the magic-number trick.
  const __m256i exponent_bits = _mm256_or_si256(_mm256_srli_epi64(bits, 52), _mm256_set1_epi64x(0x4330000000000000));
  __m256d e = _mm256_sub_pd(_mm256_castsi256_pd(exponent_bits), splat(4503599627370496.0 + 1023.0));
  e = _mm256_sub_pd(e, _mm256_and_pd(tiny, splat(52.0)));
  __m256d m = _mm256_castsi256_pd(_mm256_or_si256(_mm256_and_si256(bits, _mm256_set1_epi64x(0x000FFFFFFFFFFFFF)),
                                                  _mm256_set1_epi64x(0x3FF0000000000000)));  // [1, 2)
  const __m256d big = _mm256_cmp_pd(m, splat(1.4142135623730951), _CMP_GT_OQ);
  m = _mm256_blendv_pd(m, _mm256_mul_pd(m, splat(0.5)), big);
  e = _mm256_add_pd(e, _mm256_and_pd(big, splat(1.0)));
  const __m256d f = _mm256_sub_pd(m, splat(1.0));
  const __m256d s = _mm256_div_pd(f, _mm256_add_pd(f, splat(2.0)));
  const __m256d z = _mm256_mul_pd(s, s);
  // ln m = 2s + s R(z), R(z) = z (Lg1 + z Lg2 + ... + z^6 Lg7): fdlibm's minimax polynomial for
  // 2 atanh(s) / s - 2 on |s| < 0.1716 (error below 2^-58.45), by Estrin's scheme.
  constexpr double lg1 = 6.666666666666735130e-01, lg2 = 3.999999999940941908e-01, lg3 = 2.857142874366239149e-01,
                   lg4 = 2.222219843214978396e-01, lg5 = 1.818357216161805012e-01, lg6 = 1.531383769920937332e-01,
                   lg7 = 1.479819860511658591e-01;
  const __m256d z2 = _mm256_mul_pd(z, z), z4 = _mm256_mul_pd(z2, z2);
  const __m256d c12 = _mm256_fmadd_pd(z, splat(lg2), splat(lg1)), c34 = _mm256_fmadd_pd(z, splat(lg4), splat(lg3));
  const __m256d c56 = _mm256_fmadd_pd(z, splat(lg6), splat(lg5));
  const __m256d c14 = _mm256_fmadd_pd(c34, z2, c12), c57 = _mm256_fmadd_pd(z2, splat(lg7), c56);
  const __m256d r_of_z = _mm256_mul_pd(z, _mm256_fmadd_pd(c57, z4, c14));
  const __m256d log_m = _mm256_fmadd_pd(s, r_of_z, _mm256_add_pd(s, s));
  __m256d result = _mm256_fmadd_pd(e, splat(ln2_hi), _mm256_fmadd_pd(e, splat(ln2_lo), log_m));
  constexpr double inf = std::numeric_limits<double>::infinity();
  result = _mm256_blendv_pd(result, splat(-inf), _mm256_cmp_pd(x, _mm256_setzero_pd(), _CMP_EQ_OQ));
  result = _mm256_blendv_pd(result, splat(inf), _mm256_cmp_pd(x, splat(inf), _CMP_EQ_OQ));
  const __m256d invalid = _mm256_cmp_pd(x, _mm256_setzero_pd(), _CMP_NGE_UQ);  // x < 0 or NaN
  return _mm256_blendv_pd(result, splat(std::numeric_limits<double>::quiet_NaN()), invalid);
}

/// eq. 10 for four continuous intervals (lo < hi in every lane): the piecewise integration of
/// thompson.cpp with the actions in lanes. The pieces run from max_k lo_k over the sorted upper
/// ends; on each, the integrand f_i prod_{j != i} F_j has degree <= 3, which the 2-point
/// Gauss-Legendre rule integrates exactly. Zero-width pieces are skipped; one contender gives 1.
/// Then the clamp at thompson_floor and the renormalisation of docs/specification.md.
SUBGOAL_AVX2_INLINE __m256d thompson4(__m256d lo, __m256d hi) {
  const __m256d floor_all = lanes_max(lo);
  const __m256d contender = _mm256_cmp_pd(hi, floor_all, _CMP_GT_OQ);
  __m256d p;
  if (__builtin_popcount(static_cast<unsigned>(_mm256_movemask_pd(contender))) == 1) {
    p = _mm256_and_pd(contender, splat(1.0));
  } else {
    const __m256d inv_width = _mm256_div_pd(splat(1.0), _mm256_sub_pd(hi, lo));
    alignas(32) double upper[4];
    _mm256_store_pd(upper, _mm256_max_pd(hi, floor_all));
    const auto exchange = [&upper](int i, int j) {  // an optimal sorting network for four values
      const double a = std::min(upper[i], upper[j]), b = std::max(upper[i], upper[j]);
      upper[i] = a;
      upper[j] = b;
    };
    exchange(0, 1);
    exchange(2, 3);
    exchange(0, 2);
    exchange(1, 3);
    exchange(1, 2);
    constexpr double node0 = 0.21132486540518711775, node1 = 0.78867513459481288225;
    const __m256d one = splat(1.0);
    p = _mm256_setzero_pd();
    double x0 = _mm256_cvtsd_f64(floor_all);
    for (int m = 0; m < 4; ++m) {
      const double width = upper[m] - x0;  // a zero-width piece adds exactly 0
      {
        const __m256d start = splat(x0);
        const __m256d linear = _mm256_cmp_pd(hi, start, _CMP_GT_OQ);  // F_j rises on this piece
        const __m256d c0 = _mm256_mul_pd(_mm256_sub_pd(start, lo), inv_width);
        const __m256d cdf0 = _mm256_blendv_pd(one, _mm256_fmadd_pd(inv_width, splat(node0 * width), c0), linear);
        const __m256d cdf1 = _mm256_blendv_pd(one, _mm256_fmadd_pd(inv_width, splat(node1 * width), c0), linear);
        const __m256d integral = _mm256_add_pd(product_of_others(cdf0), product_of_others(cdf1));     // weights 1/2
        const __m256d piece = _mm256_mul_pd(integral, _mm256_mul_pd(splat(0.5 * width), inv_width));  // f_i = 1/w_i
        p = _mm256_add_pd(p, _mm256_and_pd(linear, piece));
      }
      x0 = upper[m];
    }
  }
  p = _mm256_max_pd(p, splat(thompson_floor));
  return _mm256_div_pd(p, lanes_sum(p));
}

/// eqs. 6, 7, 8 from q, U = ln pi_TS (eq. 3) and the main space's U (`ref`).
SUBGOAL_AVX2_INLINE void free_energy4(__m256d ref, const Constants& c, const FreeEnergyConfig& config, __m256d q,
                                      __m256d u, SpaceEvaluation& out) {
  // ref = U(., s, Main): u itself in the main space.
  const __m256d greedy = _mm256_cmp_pd(q, lanes_max(q), _CMP_EQ_OQ);  // ties share the greedy mass
  const int count = __builtin_popcount(static_cast<unsigned>(_mm256_movemask_pd(greedy)));
  const __m256d pi_b = _mm256_blendv_pd(splat(c.base), splat(c.greedy[count]), greedy);
  const __m256d log_b = _mm256_blendv_pd(splat(c.log_base), splat(c.log_greedy[count]), greedy);
  const double inv_alpha = 1.0 / config.alpha, inv_beta = 1.0 / config.beta;
  const __m256d hat = _mm256_fnmadd_pd(splat(inv_beta), _mm256_sub_pd(u, ref), u);  // eq. 8
  const __m256d alpha_hat = _mm256_mul_pd(splat(config.alpha), hat);
  // eq. 7 in log space with the log-sum-exp shift; pi_B = 0 (epsilon = 0, not greedy) gives pi* = 0.
  const __m256d excluded = _mm256_cmp_pd(pi_b, _mm256_setzero_pd(), _CMP_EQ_OQ);
  const __m256d log_w =
      _mm256_blendv_pd(_mm256_add_pd(log_b, alpha_hat), splat(-std::numeric_limits<double>::infinity()), excluded);
  const __m256d top = lanes_max(log_w);
  const __m256d w = exp4(_mm256_sub_pd(log_w, top));
  // eq. 6 at pi* = w / z with ln pi* = ln w - ln z and ln(pi* / pi_B) = alpha U^ - ln z (ln z of the
  // unshifted normaliser). As pi* sums to 1, F = sum_a pi*_a B_a - (1/alpha + 1/beta) ln z with
  // B_a = U^_a + (ln w_a - U_Main,a) / beta - U_a, so that ln z (a scalar ln) runs beside the sum
  // instead of before it. 0 log 0 = 0: lanes with pi* = 0 are dropped.
  const __m256d bracket = _mm256_sub_pd(
      _mm256_fmadd_pd(splat(inv_beta), _mm256_sub_pd(log_w, ref), _mm256_mul_pd(splat(inv_alpha), alpha_hat)), u);
  const __m256d present = _mm256_cmp_pd(w, _mm256_setzero_pd(), _CMP_NEQ_OQ);
  const __m256d z = lanes_sum(w);
  const double log_z = _mm256_cvtsd_f64(log4(z)) + _mm256_cvtsd_f64(top);
  const __m256d weighted = lanes_sum(_mm256_and_pd(present, _mm256_mul_pd(w, bracket)));
  _mm256_storeu_pd(out.pi_b.data(), pi_b);
  _mm256_storeu_pd(out.pi_star.data(), _mm256_div_pd(w, z));
  out.free_energy = _mm256_cvtsd_f64(_mm256_div_pd(weighted, z)) - (inv_alpha + inv_beta) * log_z;
}

/// pi_TS (eq. 10) from q and mu in lanes: thompson4, or the exact scalar code when an interval has
/// zero width (mu = 0 cannot happen for nu < 3, but the exact code handles it).
SUBGOAL_AVX2_INLINE __m256d pi_ts4(__m256d q, __m256d mu) {
  const __m256d lo = _mm256_sub_pd(q, mu), hi = _mm256_add_pd(q, mu);
  if (_mm256_movemask_pd(_mm256_cmp_pd(hi, lo, _CMP_GT_OQ)) == 0xF) return thompson4(lo, hi);
  alignas(32) double l[4], h[4], p[4];
  _mm256_store_pd(l, lo);
  _mm256_store_pd(h, hi);
  thompson_exact({l, 4}, {h, 4}, {p, 4});
  return _mm256_load_pd(p);
}

/// pi_TS, U = ln pi_TS (eq. 3), then the free energy, from q and mu in lanes. `main` is null for
/// the main space.
SUBGOAL_AVX2_INLINE void policy4(const SpaceEvaluation* main, const Constants& c, const FreeEnergyConfig& config,
                                 __m256d q, __m256d mu, SpaceEvaluation& out) {
  const __m256d pi_ts = pi_ts4(q, mu);
  const __m256d u = log4(pi_ts);
  _mm256_storeu_pd(out.pi_ts.data(), pi_ts);
  _mm256_storeu_pd(out.log_pi_ts.data(), u);
  free_energy4(main ? _mm256_loadu_pd(main->log_pi_ts.data()) : u, c, config, q, u, out);
}

/// eqs. 12-13 in lanes: the interval half-widths from n, S1, S2.
SUBGOAL_AVX2_INLINE __m256d widths4(__m256d n, __m256d s1, __m256d s2, double log_term) {
  const __m256d radicand =
      _mm256_div_pd(_mm256_fmsub_pd(n, s2, _mm256_mul_pd(s1, s1)), _mm256_mul_pd(n, _mm256_sub_pd(n, splat(1.0))));
  const __m256d sd = _mm256_and_pd(_mm256_cmp_pd(n, splat(2.0), _CMP_GE_OQ),
                                   _mm256_sqrt_pd(_mm256_max_pd(radicand, _mm256_setzero_pd())));
  const __m256d inv_count =
      _mm256_blendv_pd(_mm256_div_pd(splat(1.0), n), splat(1.0), _mm256_cmp_pd(n, _mm256_setzero_pd(), _CMP_EQ_OQ));
  const __m256d t = _mm256_mul_pd(splat(log_term), inv_count);
  return _mm256_fmadd_pd(sd, _mm256_sqrt_pd(_mm256_add_pd(t, t)), _mm256_mul_pd(splat(3.0), t));
}

/// Widths, then the policy part, from statistics in lanes (q already the space's Q).
SUBGOAL_AVX2_INLINE void space4(__m256d n, __m256d s1, __m256d s2, __m256d q, const SpaceEvaluation* main,
                                double epsilon, const FreeEnergyConfig& config, SpaceEvaluation& out) {
  const Constants& c = constants(config.nu, epsilon);
  const __m256d mu = widths4(n, s1, s2, c.log_term);
  out.num_actions = 4;
  _mm256_storeu_pd(out.q.data(), q);
  _mm256_storeu_pd(out.n.data(), n);
  _mm256_storeu_pd(out.mu.data(), mu);
  policy4(main, c, config, q, mu, out);
}

/// Four rows {n, S1, S2, Q} (one per action) to the vectors n, S1, S2, Q over the actions.
SUBGOAL_AVX2_INLINE void transpose4(__m256d r0, __m256d r1, __m256d r2, __m256d r3, __m256d& n, __m256d& s1,
                                    __m256d& s2, __m256d& q) {
  const __m256d t0 = _mm256_unpacklo_pd(r0, r1), t1 = _mm256_unpackhi_pd(r0, r1);  // n0 n1 S2_0 S2_1 | S1 S1 Q Q
  const __m256d t2 = _mm256_unpacklo_pd(r2, r3), t3 = _mm256_unpackhi_pd(r2, r3);
  n = _mm256_permute2f128_pd(t0, t2, 0x20);
  s2 = _mm256_permute2f128_pd(t0, t2, 0x31);
  s1 = _mm256_permute2f128_pd(t1, t3, 0x20);
  q = _mm256_permute2f128_pd(t1, t3, 0x31);
}

SUBGOAL_AVX2 void evaluate_space4(const ActionStats* stats, const SpaceEvaluation* main, double epsilon,
                                  const FreeEnergyConfig& config, SpaceEvaluation& out) {
  __m256d n, s1, s2, q;
  transpose4(_mm256_loadu_pd(&stats[0].n), _mm256_loadu_pd(&stats[1].n), _mm256_loadu_pd(&stats[2].n),
             _mm256_loadu_pd(&stats[3].n), n, s1, s2, q);
  space4(n, s1, s2, q, main, epsilon, config, out);
}

/// eq. 28 in lanes: the sums of n, S1, S2 over the neighbours' rows and the n-weighted mean of Q
/// (the plain mean where no neighbour was updated).
SUBGOAL_AVX2_INLINE void aggregate4(const ActionStats* const* rows, std::size_t count, __m256d& n, __m256d& s1,
                                    __m256d& s2, __m256d& q) {
  // Per action the sums of {n, S1, S2, Q} (one vector per action) and of n Q (lane 0).
  __m256d sum0 = _mm256_setzero_pd(), sum1 = sum0, sum2 = sum0, sum3 = sum0;
  __m256d nq0 = sum0, nq1 = sum0, nq2 = sum0, nq3 = sum0;
  constexpr int q_to_lane0 = 3;  // _mm256_permute4x64_pd selector: lane 0 <- lane 3 (Q)
  for (std::size_t k = 0; k < count; ++k) {
    const ActionStats* row = rows[k];
    const __m256d a0 = _mm256_loadu_pd(&row[0].n), a1 = _mm256_loadu_pd(&row[1].n);
    const __m256d a2 = _mm256_loadu_pd(&row[2].n), a3 = _mm256_loadu_pd(&row[3].n);
    sum0 = _mm256_add_pd(sum0, a0);
    sum1 = _mm256_add_pd(sum1, a1);
    sum2 = _mm256_add_pd(sum2, a2);
    sum3 = _mm256_add_pd(sum3, a3);
    nq0 = _mm256_fmadd_pd(a0, _mm256_permute4x64_pd(a0, q_to_lane0), nq0);
    nq1 = _mm256_fmadd_pd(a1, _mm256_permute4x64_pd(a1, q_to_lane0), nq1);
    nq2 = _mm256_fmadd_pd(a2, _mm256_permute4x64_pd(a2, q_to_lane0), nq2);
    nq3 = _mm256_fmadd_pd(a3, _mm256_permute4x64_pd(a3, q_to_lane0), nq3);
  }
  __m256d q_sum;
  transpose4(sum0, sum1, sum2, sum3, n, s1, s2, q_sum);
  const __m256d nq =
      _mm256_permute2f128_pd(_mm256_unpacklo_pd(nq0, nq1), _mm256_unpacklo_pd(nq2, nq3), 0x20);  // lanes 0 of each
  q = _mm256_blendv_pd(_mm256_div_pd(q_sum, splat(static_cast<double>(count))), _mm256_div_pd(nq, n),
                       _mm256_cmp_pd(n, _mm256_setzero_pd(), _CMP_GT_OQ));
}

SUBGOAL_AVX2 void aggregation4(const ActionStats* const* rows, std::size_t count, const SpaceEvaluation& main,
                               double epsilon, const FreeEnergyConfig& config, SpaceEvaluation& out) {
  __m256d n, s1, s2, q;
  aggregate4(rows, count, n, s1, s2, q);
  space4(n, s1, s2, q, &main, epsilon, config, out);
}

/// The main space's policy part (from its cached q and mu) and the whole aggregation space in one
/// body, so that the two independent chains overlap; only the aggregation's last part (eq. 8)
/// waits for the main space's U.
SUBGOAL_AVX2 void both4(const ActionStats* const* rows, std::size_t count, double epsilon,
                        const FreeEnergyConfig& config, SpaceEvaluation& main, SpaceEvaluation& agg) {
  const Constants& c = constants(config.nu, epsilon);
  __m256d n, s1, s2, agg_q;
  aggregate4(rows, count, n, s1, s2, agg_q);
  const __m256d agg_mu = widths4(n, s1, s2, c.log_term);
  const __m256d main_q = _mm256_loadu_pd(main.q.data()), main_mu = _mm256_loadu_pd(main.mu.data());
  const __m256d main_ts = pi_ts4(main_q, main_mu), agg_ts = pi_ts4(agg_q, agg_mu);
  const __m256d main_u = log4(main_ts), agg_u = log4(agg_ts);
  agg.num_actions = 4;
  _mm256_storeu_pd(agg.q.data(), agg_q);
  _mm256_storeu_pd(agg.n.data(), n);
  _mm256_storeu_pd(agg.mu.data(), agg_mu);
  _mm256_storeu_pd(main.pi_ts.data(), main_ts);
  _mm256_storeu_pd(main.log_pi_ts.data(), main_u);
  _mm256_storeu_pd(agg.pi_ts.data(), agg_ts);
  _mm256_storeu_pd(agg.log_pi_ts.data(), agg_u);
  free_energy4(main_u, c, config, main_q, main_u, main);
  free_energy4(main_u, c, config, agg_q, agg_u, agg);
}

SUBGOAL_AVX2 void log4_array(const double* in, double* out) { _mm256_storeu_pd(out, log4(_mm256_loadu_pd(in))); }
SUBGOAL_AVX2 void exp4_array(const double* in, double* out) { _mm256_storeu_pd(out, exp4(_mm256_loadu_pd(in))); }

SUBGOAL_AVX2 void policy4_from_out(const SpaceEvaluation* main, double epsilon, const FreeEnergyConfig& config,
                                   SpaceEvaluation& out) {
  policy4(main, constants(config.nu, epsilon), config, _mm256_loadu_pd(out.q.data()), _mm256_loadu_pd(out.mu.data()),
          out);
}

}  // namespace

bool cpu_has_fast_kernel() noexcept {
  static const bool available = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return available;
}

bool fast_kernel_available() noexcept { return cpu_has_fast_kernel() && !fast_kernel_switched_off(); }

void detail::evaluate_space_fast(std::span<const ActionStats> stats, const SpaceEvaluation* main, double epsilon,
                                 const FreeEnergyConfig& config, SpaceEvaluation& out) noexcept {
  assert(stats.size() == 4 && cpu_has_fast_kernel());
  evaluate_space4(stats.data(), main, epsilon, config, out);
}

void detail::space_policy_fast(const SpaceEvaluation* main, double epsilon, const FreeEnergyConfig& config,
                               SpaceEvaluation& out) noexcept {
  assert(out.num_actions == 4 && cpu_has_fast_kernel());
  policy4_from_out(main, epsilon, config, out);
}

void detail::aggregation_space_fast(std::span<const ActionStats* const> rows, const SpaceEvaluation& main,
                                    double epsilon, const FreeEnergyConfig& config, SpaceEvaluation& out) noexcept {
  assert(!rows.empty() && cpu_has_fast_kernel());
  aggregation4(rows.data(), rows.size(), main, epsilon, config, out);
}

void detail::both_spaces_fast(std::span<const ActionStats* const> rows, double epsilon, const FreeEnergyConfig& config,
                              SpaceEvaluation& main, SpaceEvaluation& out) noexcept {
  assert(!rows.empty() && main.num_actions == 4 && cpu_has_fast_kernel());
  both4(rows.data(), rows.size(), epsilon, config, main, out);
}

void detail::fast_log4(const double* in, double* out) noexcept { log4_array(in, out); }
void detail::fast_exp4(const double* in, double* out) noexcept { exp4_array(in, out); }

#else  // no AVX2 kernel in this build: fast_kernel_available() is false and the source never calls these

bool cpu_has_fast_kernel() noexcept { return false; }

bool fast_kernel_available() noexcept { return false; }

void detail::evaluate_space_fast(std::span<const ActionStats> stats, const SpaceEvaluation* main, double epsilon,
                                 const FreeEnergyConfig& config, SpaceEvaluation& out) noexcept {
  evaluate_space(stats, main, epsilon, config, out);
}

void detail::space_policy_fast(const SpaceEvaluation* main, double epsilon, const FreeEnergyConfig& config,
                               SpaceEvaluation& out) noexcept {
  std::array<double, max_actions> lo, hi;
  for (int a = 0; a < out.num_actions; ++a) {
    lo[a] = out.q[a] - out.mu[a];
    hi[a] = out.q[a] + out.mu[a];
  }
  const auto n = static_cast<std::size_t>(out.num_actions);
  thompson_exact({lo.data(), n}, {hi.data(), n}, {out.pi_ts.data(), n});
  for (int a = 0; a < out.num_actions; ++a) out.log_pi_ts[a] = std::log(out.pi_ts[a]);
  evaluate_free_energy(main, epsilon, config, out);
}

void detail::aggregation_space_fast(std::span<const ActionStats* const> rows, const SpaceEvaluation& main,
                                    double epsilon, const FreeEnergyConfig& config, SpaceEvaluation& out) noexcept {
  std::array<ActionStats, max_actions> agg;
  aggregate_stats(rows, 4, {agg.data(), 4});
  evaluate_space({agg.data(), 4}, &main, epsilon, config, out);
}

void detail::both_spaces_fast(std::span<const ActionStats* const> rows, double epsilon, const FreeEnergyConfig& config,
                              SpaceEvaluation& main, SpaceEvaluation& out) noexcept {
  space_policy_fast(nullptr, epsilon, config, main);
  aggregation_space_fast(rows, main, epsilon, config, out);
}

void detail::fast_log4(const double* in, double* out) noexcept {
  for (int k = 0; k < 4; ++k) out[k] = std::log(in[k]);
}
void detail::fast_exp4(const double* in, double* out) noexcept {
  for (int k = 0; k < 4; ++k) out[k] = std::exp(in[k]);
}

#endif

}  // namespace subgoal
