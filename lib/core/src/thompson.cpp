#include "subgoal/thompson.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <type_traits>

namespace subgoal {

namespace {

/// g-point Gauss-Legendre rules on [0, 1]: exact for polynomials of degree <= 2g - 1.
struct GaussRule {
  int points;
  double node[4];
  double weight[4];
};
constexpr GaussRule gauss_rules[4] = {
    {1, {0.5}, {1.0}},
    {2, {0.21132486540518711775, 0.78867513459481288225}, {0.5, 0.5}},
    {3, {0.11270166537925831148, 0.5, 0.88729833462074168852}, {5.0 / 18.0, 8.0 / 18.0, 5.0 / 18.0}},
    {4,
     {0.06943184420297371239, 0.33000947820757186760, 0.66999052179242813240, 0.93056815579702628761},
     {0.17392742256872692869, 0.32607257743127307131, 0.32607257743127307131, 0.17392742256872692869}},
};

/// Calls f(std::integral_constant<int, K>{}) for the run-time count 1 <= k <= Max, so that the
/// kernels see a compile-time size.
template <int Max, int K = 1, class F>
void with_count(int k, F&& f) {
  if constexpr (K < Max) {
    if (k > K) return with_count<Max, K + 1>(k, f);
  }
  f(std::integral_constant<int, K>{});
}

/// The continuous part of p_i = P(X_i is the maximum) for K intervals; `floor_all` = max_k lo_k.
/// Below floor_all some F_k is 0, so the pieces run from floor_all over the sorted upper ends (ends
/// below floor_all are raised to it). On a piece every F_j is 1 (x >= hi_j, or a point mass below
/// x) or linear, and f_i is non-zero exactly when F_i is linear, so the integrand
/// f_i prod_{j != i} F_j is a polynomial of degree k - 1 (k = the number of linear F_j), which
/// g-point Gauss-Legendre quadrature with 2g - 1 >= k - 1 integrates exactly; every term is
/// non-negative (no cancellation). No branch depends on the data: an F_j = 1 enters the prefix and
/// suffix products as a factor 1 (x * 1 = x exactly, so dropping intervals that lie below every
/// piece changes no bit), and a repeated end gives a zero-width piece, which adds exactly 0.
/// K is a template parameter so the loops unroll.
template <int K>
void integrate_pieces(const double* lo, const double* hi, double floor_all, double* p) noexcept {
  std::array<double, K> inv_width, upper;
  for (int k = 0; k < K; ++k) {
    inv_width[k] = hi[k] > lo[k] ? 1.0 / (hi[k] - lo[k]) : 0.0;
    upper[k] = std::max(hi[k], floor_all);
  }
  for (int i = 1; i < K; ++i)  // insertion sorting network of min/max exchanges
    for (int j = i; j > 0; --j) {
      const double a = std::min(upper[j - 1], upper[j]), b = std::max(upper[j - 1], upper[j]);
      upper[j - 1] = a;
      upper[j] = b;
    }
  for (int k = 0; k < K; ++k) p[k] = 0.0;
  double x0 = floor_all;
  for (int m = 0; m < K; ++m) {
    const double width = upper[m] - x0;
    std::array<bool, K> linear;
    std::array<double, K> c0;
    int count = 0;
    for (int j = 0; j < K; ++j) {
      linear[j] = hi[j] != lo[j] && x0 < hi[j];
      count += linear[j];
      c0[j] = (x0 - lo[j]) * inv_width[j];
    }
    // count = 0 only on a zero-width piece (it adds 0 whatever the rule).
    const GaussRule& rule = gauss_rules[(std::max(count, 1) + 1) / 2 - 1];
    std::array<double, K> integral{};
    for (int q = 0; q < rule.points; ++q) {
      const double y = rule.node[q] * width;
      std::array<double, K> cdf;
      for (int j = 0; j < K; ++j) cdf[j] = linear[j] ? c0[j] + inv_width[j] * y : 1.0;
      std::array<double, K + 1> prefix, suffix;  // prod_{b != a} F_b(y) without division
      prefix[0] = 1.0;
      for (int b = 0; b < K; ++b) prefix[b + 1] = prefix[b] * cdf[b];
      suffix[K] = 1.0;
      for (int b = K - 1; b >= 0; --b) suffix[b] = suffix[b + 1] * cdf[b];
      for (int a = 0; a < K; ++a) integral[a] += rule.weight[q] * prefix[a] * suffix[a + 1];
    }
    for (int a = 0; a < K; ++a) p[a] += linear[a] ? integral[a] * width * inv_width[a] : 0.0;  // f_i = 1 / w_i
    x0 = upper[m];
  }
}

/// Point masses (zero-width intervals) at c: every other variable must fall below c; point masses
/// at c tie. Sets p_i for each point mass i.
template <int N>
void point_masses(const double* lo, const double* hi, double* p) noexcept {
  for (int i = 0; i < N; ++i) {
    if (hi[i] != lo[i]) continue;
    const double c = lo[i];
    int ties = 1;
    double q = 1.0;
    for (int j = 0; j < N && q > 0.0; ++j) {
      if (j == i) continue;
      if (hi[j] == lo[j]) {
        if (lo[j] > c)
          q = 0.0;
        else if (lo[j] == c)
          ++ties;
      } else if (c <= lo[j]) {
        q = 0.0;
      } else if (c < hi[j]) {
        q *= (c - lo[j]) / (hi[j] - lo[j]);
      }
    }
    p[i] = q / ties;
  }
}

/// Clamp below at `thompson_floor` and renormalise (docs/specification.md, eq. 10).
void clamp_and_normalise(const double* p, int n, double* out) noexcept {
  double total = 0.0;
  for (int i = 0; i < n; ++i) {
    out[i] = std::max(p[i], thompson_floor);
    total += out[i];
  }
  for (int i = 0; i < n; ++i) out[i] /= total;
}

/// The exact computation for N actions.
template <int N>
void thompson_exact_n(const double* lo, const double* hi, double* out, bool reduce) noexcept {
  constexpr int n = N;
  double floor_all = lo[0];  // below max_k lo_k some F_k is 0, so no piece below it contributes
  bool continuous = true;
  for (int k = 0; k < n; ++k) {
    floor_all = std::max(floor_all, lo[k]);
    continuous &= hi[k] > lo[k];
  }
  std::array<double, 8> p{};
  if (!reduce || !continuous) {
    integrate_pieces<N>(lo, hi, floor_all, p.data());
    point_masses<N>(lo, hi, p.data());
    return clamp_and_normalise(p.data(), n, out);
  }
  // Only the contenders, the intervals reaching above floor_all, can be the maximum: the others lie
  // wholly below the top interval, so their p is 0 and their F is 1 on every piece. Dropping them
  // (in index order) changes no bit of integrate_pieces, and once values settle most states have
  // a single contender (about 3/4 of the evaluations on four-rooms), whose one piece gives w / w.
  std::array<int, 8> index;
  std::array<double, 8> clo{}, chi{};
  int k = 0;
  for (int j = 0; j < n; ++j) {
    if (!(hi[j] > floor_all)) continue;
    index[k] = j;
    clo[k] = lo[j];
    chi[k] = hi[j];
    ++k;
  }
  if (k == 1) {
    const double width = chi[0] - clo[0];
    p[index[0]] = width * (1.0 / width);  // integral * width * c1 of the single piece
  } else {
    std::array<double, 8> cp;
    with_count<N>(k, [&](auto size) { integrate_pieces<size()>(clo.data(), chi.data(), floor_all, cp.data()); });
    for (int a = 0; a < k; ++a) p[index[a]] = cp[a];
  }
  clamp_and_normalise(p.data(), n, out);
}

}  // namespace

void thompson_exact(std::span<const double> lo, std::span<const double> hi, std::span<double> out) {
  assert(!lo.empty() && lo.size() <= 8 && hi.size() == lo.size() && out.size() == lo.size());
  with_count<8>(static_cast<int>(lo.size()),
                [&](auto size) { thompson_exact_n<size()>(lo.data(), hi.data(), out.data(), true); });
}

void detail::thompson_exact_unreduced(std::span<const double> lo, std::span<const double> hi, std::span<double> out) {
  assert(!lo.empty() && lo.size() <= 8 && hi.size() == lo.size() && out.size() == lo.size());
  with_count<8>(static_cast<int>(lo.size()),
                [&](auto size) { thompson_exact_n<size()>(lo.data(), hi.data(), out.data(), false); });
}

void thompson_monte_carlo(std::span<const double> lo, std::span<const double> hi, std::span<double> out, int samples,
                          Rng& rng) {
  const int n = static_cast<int>(lo.size());
  std::fill(out.begin(), out.end(), 0.0);
  std::array<double, 16> x{};
  for (int s = 0; s < samples; ++s) {
    double best = -INFINITY;
    int ties = 0;
    for (int k = 0; k < n; ++k) {
      x[k] = lo[k] + (hi[k] - lo[k]) * rng.uniform();
      if (x[k] > best) {
        best = x[k];
        ties = 1;
      } else if (x[k] == best)
        ++ties;
    }
    for (int k = 0; k < n; ++k)
      if (x[k] == best) out[k] += 1.0 / ties;
  }
  for (double& v : out) v /= samples;
}

double interval_half_width(double n, double s1, double s2, double nu) noexcept {
  return interval_half_width_from_log(n, s1, s2, std::log(3.0 / nu));
}

}  // namespace subgoal
