// thompson.hpp: exact pi_TS for uniform beliefs (eq. 10), its Monte-Carlo oracle, and the interval
// half-width of eqs. 11-13.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <vector>

#include "core_test_helpers.hpp"
#include "subgoal/random.hpp"
#include "subgoal/thompson.hpp"

using namespace subgoal;

namespace {

std::vector<double> exact(const std::vector<double>& lo, const std::vector<double>& hi) {
  std::vector<double> out(lo.size());
  thompson_exact(lo, hi, out);
  return out;
}

double sum(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0); }

// The clamp: a probability 0 becomes 1e-12 before renormalising by 1 + k 1e-12.
constexpr double tiny = 1e-12;

// A naive oracle independent of the piecewise-polynomial code: midpoint-rule integration of
// f_i(x) prod_{j != i} F_j(x) on a fine grid (continuous beliefs only).
std::vector<double> numeric(const std::vector<double>& lo, const std::vector<double>& hi, int cells = 200000) {
  const std::size_t n = lo.size();
  std::vector<double> out(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double w = hi[i] - lo[i];
    const double h = w / cells;
    double acc = 0.0;
    for (int k = 0; k < cells; ++k) {
      const double x = lo[i] + (k + 0.5) * h;
      double prod = 1.0;
      for (std::size_t j = 0; j < n; ++j) {
        if (j == i) continue;
        prod *= std::clamp((x - lo[j]) / (hi[j] - lo[j]), 0.0, 1.0);
      }
      acc += prod * h;
    }
    out[i] = acc / w;
  }
  return out;
}

}  // namespace

TEST_CASE("thompson: identical intervals give the uniform distribution") {
  for (std::size_t n = 1; n <= 8; ++n) {
    CAPTURE(n);
    const std::vector<double> lo(n, -2.5), hi(n, 4.0);
    const auto p = exact(lo, hi);
    for (double v : p) CHECK(v == doctest::Approx(1.0 / static_cast<double>(n)).epsilon(1e-13));
    CHECK(sum(p) == doctest::Approx(1.0).epsilon(1e-15));
  }
  // Identical point masses: a tie split evenly.
  const auto p = exact({0.5, 0.5, 0.5}, {0.5, 0.5, 0.5});
  for (double v : p) CHECK(v == doctest::Approx(1.0 / 3.0).epsilon(1e-15));
}

TEST_CASE("thompson: a single action has probability 1") {
  CHECK(exact({-1.0}, {2.0}) == std::vector<double>{1.0});
  CHECK(exact({3.0}, {3.0}) == std::vector<double>{1.0});
}

TEST_CASE("thompson: disjoint intervals are one-hot up to the 1e-12 clamp") {
  const auto p = exact({0.0, 2.0, 4.0}, {1.0, 3.0, 5.0});
  const double z = 1.0 + 2 * tiny;
  CHECK(p[0] == doctest::Approx(tiny / z).epsilon(1e-9));
  CHECK(p[1] == doctest::Approx(tiny / z).epsilon(1e-9));
  CHECK(p[2] == doctest::Approx(1.0 / z).epsilon(1e-15));
  CHECK(p[0] > 0.0);
  // Touching intervals [0,1] and [1,2]: X2 > X1 almost surely.
  const auto q = exact({0.0, 1.0}, {1.0, 2.0});
  CHECK(q[0] == doctest::Approx(tiny).epsilon(1e-9));
  CHECK(q[1] == doctest::Approx(1.0 / (1.0 + tiny)).epsilon(1e-15));
  // Order does not matter.
  const auto r = exact({4.0, 0.0, 2.0}, {5.0, 1.0, 3.0});
  CHECK(r[0] == doctest::Approx(1.0 / z).epsilon(1e-15));
}

TEST_CASE("thompson: zero-width intervals are point masses, ties of point masses split evenly") {
  SUBCASE("a point mass at 0.5 against U[0,1]: 1/2 each") {
    const auto p = exact({0.5, 0.0}, {0.5, 1.0});
    CHECK(p[0] == doctest::Approx(0.5).epsilon(1e-14));
    CHECK(p[1] == doctest::Approx(0.5).epsilon(1e-14));
  }
  SUBCASE("a point mass at 0.25 against U[0,1]: P(point max) = P(U < 0.25) = 0.25") {
    const auto p = exact({0.25, 0.0}, {0.25, 1.0});
    CHECK(p[0] == doctest::Approx(0.25).epsilon(1e-14));
    CHECK(p[1] == doctest::Approx(0.75).epsilon(1e-14));
  }
  SUBCASE("a point mass at an interval's upper end wins surely, at its lower end loses surely") {
    const auto top = exact({1.0, 0.0}, {1.0, 1.0});
    CHECK(top[0] == doctest::Approx(1.0 / (1.0 + tiny)).epsilon(1e-15));
    CHECK(top[1] == doctest::Approx(tiny).epsilon(1e-9));
    const auto bottom = exact({0.0, 0.0}, {0.0, 1.0});
    CHECK(bottom[0] == doctest::Approx(tiny).epsilon(1e-9));
    CHECK(bottom[1] == doctest::Approx(1.0 / (1.0 + tiny)).epsilon(1e-15));
  }
  SUBCASE("two point masses: the larger wins, equal ones tie") {
    const auto p = exact({1.0, 2.0}, {1.0, 2.0});
    CHECK(p[1] == doctest::Approx(1.0 / (1.0 + tiny)).epsilon(1e-15));
    const auto t = exact({1.0, 1.0, 0.0}, {1.0, 1.0, 0.0});
    CHECK(t[0] == doctest::Approx(0.5).epsilon(1e-12));
    CHECK(t[1] == doctest::Approx(0.5).epsilon(1e-12));
    CHECK(t[2] == doctest::Approx(tiny).epsilon(1e-9));
  }
  SUBCASE("two tied point masses at 0.5 and U[0,1]: U wins 1/2, the points share 1/2") {
    const auto p = exact({0.5, 0.5, 0.0}, {0.5, 0.5, 1.0});
    CHECK(p[0] == doctest::Approx(0.25).epsilon(1e-14));
    CHECK(p[1] == doctest::Approx(0.25).epsilon(1e-14));
    CHECK(p[2] == doctest::Approx(0.5).epsilon(1e-14));
  }
  SUBCASE("a point mass inside another's interval, hand-computed") {
    // X1 ~ U[0,1], X2 = 0.3 (point), X3 ~ U[0.2,0.6].
    // P(X2 max) = P(X1 < 0.3) P(X3 < 0.3) = 0.3 * (0.1/0.4) = 0.075.
    // P(X3 max) = int_{0.2}^{0.6} (1/0.4) [x > 0.3] F1(x) dx = 2.5 int_{0.3}^{0.6} x dx
    //           = 2.5 (0.36 - 0.09)/2 = 0.3375.
    // P(X1 max) = int_0^1 [x > 0.3] F3(x) dx = int_{0.3}^{0.6} (x-0.2)/0.4 dx + 0.4
    //           = 2.5 (0.16 - 0.01)/2 + 0.4 = 0.5875 (= 1 - 0.075 - 0.3375).
    const auto p = exact({0.0, 0.3, 0.2}, {1.0, 0.3, 0.6});
    CHECK(p[0] == doctest::Approx(0.5875).epsilon(1e-13));
    CHECK(p[1] == doctest::Approx(0.075).epsilon(1e-13));
    CHECK(p[2] == doctest::Approx(0.3375).epsilon(1e-13));
  }
}

TEST_CASE("thompson: nested and overlapping intervals, hand-computed") {
  SUBCASE("X1 ~ U[0,1], X2 ~ U[0.25,0.75]") {
    // P(X2 > X1) = int_{0.25}^{0.75} f2(x) F1(x) dx = int_{0.25}^{0.75} 2 x dx = 0.75^2 - 0.25^2
    //            = 0.5625 - 0.0625 = 0.5 (both symmetric about 0.5, so it must be 1/2).
    const auto p = exact({0.0, 0.25}, {1.0, 0.75});
    CHECK(p[0] == doctest::Approx(0.5).epsilon(1e-14));
    CHECK(p[1] == doctest::Approx(0.5).epsilon(1e-14));
  }
  SUBCASE("X1 ~ U[0,1], X2 ~ U[0.5,1]") {
    // P(X2 > X1) = int_{0.5}^{1} 2 x dx = 1 - 0.25 = 0.75.
    const auto p = exact({0.0, 0.5}, {1.0, 1.0});
    CHECK(p[0] == doctest::Approx(0.25).epsilon(1e-14));
    CHECK(p[1] == doctest::Approx(0.75).epsilon(1e-14));
  }
  SUBCASE("X1, X2 ~ U[0,1], X3 ~ U[0.5,1]") {
    // P(X3 max) = int_{0.5}^{1} 2 x^2 dx = (2/3)(1 - 1/8) = 7/12; X1, X2 share the rest: 5/24 each.
    const auto p = exact({0.0, 0.0, 0.5}, {1.0, 1.0, 1.0});
    CHECK(p[0] == doctest::Approx(5.0 / 24.0).epsilon(1e-14));
    CHECK(p[1] == doctest::Approx(5.0 / 24.0).epsilon(1e-14));
    CHECK(p[2] == doctest::Approx(7.0 / 12.0).epsilon(1e-14));
  }
  SUBCASE("X1 ~ U[0,2], X2 ~ U[1,3]") {
    // X1 > X2 needs both in [1,2] (prob 1/2 * 1/2) and then X1 above X2 (1/2): 1/8.
    const auto p = exact({0.0, 1.0}, {2.0, 3.0});
    CHECK(p[0] == doctest::Approx(0.125).epsilon(1e-14));
    CHECK(p[1] == doctest::Approx(0.875).epsilon(1e-14));
  }
  SUBCASE("X0 ~ U[-3,3], X1 ~ U[0,3] (the free-energy test's main space)") {
    // P(X1 > X0) = int_0^3 (1/3) (x+3)/6 dx = (1/18)(4.5 + 9) = 0.75.
    const auto p = exact({-3.0, 0.0}, {3.0, 3.0});
    CHECK(p[1] == doctest::Approx(0.75).epsilon(1e-14));
  }
}

TEST_CASE("thompson: invariant under permutation and under increasing affine maps") {
  const std::uint64_t seed = 8080;
  CAPTURE(seed);
  Rng rng(seed);
  for (int trial = 0; trial < 200; ++trial) {
    CAPTURE(trial);
    const int n = 2 + rng.below(5);
    std::vector<double> lo(static_cast<std::size_t>(n)), hi(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) {
      const double c = 2 * rng.uniform() - 1, w = rng.below(6) == 0 ? 0.0 : rng.uniform();
      lo[static_cast<std::size_t>(k)] = c - w;
      hi[static_cast<std::size_t>(k)] = c + w;
    }
    const auto p = exact(lo, hi);
    CHECK(sum(p) == doctest::Approx(1.0).epsilon(1e-14));
    for (double v : p) CHECK(v >= tiny / 2);
    // Reversed order.
    std::vector<double> rlo(lo.rbegin(), lo.rend()), rhi(hi.rbegin(), hi.rend());
    const auto rp = exact(rlo, rhi);
    for (int k = 0; k < n; ++k)
      CHECK(rp[static_cast<std::size_t>(n - 1 - k)] == doctest::Approx(p[static_cast<std::size_t>(k)]).epsilon(1e-10));
    // x -> 4x + 3 (exact in binary for these values up to rounding of the addition).
    std::vector<double> alo(lo), ahi(hi);
    for (int k = 0; k < n; ++k) {
      alo[static_cast<std::size_t>(k)] = 4 * lo[static_cast<std::size_t>(k)] + 3;
      ahi[static_cast<std::size_t>(k)] = 4 * hi[static_cast<std::size_t>(k)] + 3;
    }
    const auto ap = exact(alo, ahi);
    for (int k = 0; k < n; ++k) {
      const double a = ap[static_cast<std::size_t>(k)], b = p[static_cast<std::size_t>(k)];
      CHECK(std::fabs(a - b) < 1e-10);
    }
  }
}

TEST_CASE("thompson: exact agrees with numerical integration on random continuous interval sets") {
  const std::uint64_t seed = 4242;
  CAPTURE(seed);
  Rng rng(seed);
  for (int trial = 0; trial < 20; ++trial) {
    CAPTURE(trial);
    const int n = 2 + rng.below(4);
    std::vector<double> lo(static_cast<std::size_t>(n)), hi(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) {
      const double c = 2 * rng.uniform() - 1, w = 0.05 + rng.uniform();
      lo[static_cast<std::size_t>(k)] = c - w;
      hi[static_cast<std::size_t>(k)] = c + w;
    }
    const auto p = exact(lo, hi);
    const auto q = numeric(lo, hi, 20000);
    for (int k = 0; k < n; ++k) {
      CAPTURE(k);
      CHECK(std::fabs(p[static_cast<std::size_t>(k)] - q[static_cast<std::size_t>(k)]) < 1e-6);
    }
  }
}

TEST_CASE("thompson: dropping the intervals that cannot be the maximum changes no bit") {
  // thompson_exact integrates only the intervals reaching above max_k lo_k; the unreduced
  // computation integrates all of them. Random sets of 1..8 intervals where some lie wholly below
  // the top one, some touch it (hi = max lo exactly), some overlap, some repeat an interval or an
  // upper end, and some are point masses.
  const std::uint64_t seed = 99;
  CAPTURE(seed);
  Rng rng(seed);
  int reduced_sets = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    CAPTURE(trial);
    const int n = 1 + rng.below(8);
    std::vector<double> lo(static_cast<std::size_t>(n)), hi(static_cast<std::size_t>(n));
    const double top_lo = rng.uniform();
    for (int k = 0; k < n; ++k) {
      const auto i = static_cast<std::size_t>(k);
      const int kind = rng.below(5);
      const double w = 0.01 + rng.uniform();
      if (kind == 0) {  // wholly below
        hi[i] = top_lo - rng.uniform();
        lo[i] = hi[i] - w;
      } else if (kind == 1) {  // touching from below
        hi[i] = top_lo;
        lo[i] = top_lo - w;
      } else if (kind == 3 && k > 0) {  // the previous interval again, or its upper end again
        hi[i] = hi[i - 1];
        lo[i] = trial % 2 == 0 ? lo[i - 1] : hi[i] - w;
      } else if (kind == 2 && trial % 10 == 0) {  // a point mass (the unreduced path is taken)
        lo[i] = hi[i] = top_lo - 0.5 + rng.uniform();
      } else {  // overlapping
        lo[i] = top_lo - rng.uniform();
        hi[i] = lo[i] + w + 1.0;
      }
    }
    lo[static_cast<std::size_t>(rng.below(n))] = top_lo;  // one interval starts at max lo
    for (int k = 0; k < n; ++k)
      hi[static_cast<std::size_t>(k)] = std::max(hi[static_cast<std::size_t>(k)], lo[static_cast<std::size_t>(k)]);
    const double floor_all = *std::max_element(lo.begin(), lo.end());
    reduced_sets += std::count_if(hi.begin(), hi.end(), [&](double h) { return h <= floor_all; }) > 0;
    std::vector<double> reduced(lo.size()), unreduced(lo.size());
    thompson_exact(lo, hi, reduced);
    detail::thompson_exact_unreduced(lo, hi, unreduced);
    for (int k = 0; k < n; ++k) {
      CAPTURE(k);
      CHECK(reduced[static_cast<std::size_t>(k)] == unreduced[static_cast<std::size_t>(k)]);
    }
  }
  CHECK(reduced_sets > 1000);  // the sets do exercise the reduction
}

TEST_CASE("thompson: exact agrees with Monte-Carlo on random interval sets (200k samples, 4.5 sigma)") {
  // 40 random sets of 2..5 intervals: centres in [-1, 1], half-widths in [0, 1], about one interval
  // in six a point mass and one set in five with a repeated interval. The Monte-Carlo estimate of
  // p has standard error sqrt(p (1 - p) / N); we allow 4.5 of them (plus 1e-9 for clamped zeros).
  // Below about 5 expected hits the normal approximation understates the binomial's upper tail
  // (trial 12 has p = 1.73e-5, i.e. 3.5 expected hits; 5e7 samples confirm the exact value), so
  // the variance is floored at that of 5 hits.
  const std::uint64_t seed = 1;
  CAPTURE(seed);
  Rng gen(seed);
  const int samples = 200000;
  for (int trial = 0; trial < 40; ++trial) {
    CAPTURE(trial);
    const int n = 2 + gen.below(4);
    std::vector<double> lo(static_cast<std::size_t>(n)), hi(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) {
      const double c = 2 * gen.uniform() - 1;
      const double w = gen.below(6) == 0 ? 0.0 : gen.uniform();
      lo[static_cast<std::size_t>(k)] = c - w;
      hi[static_cast<std::size_t>(k)] = c + w;
    }
    if (gen.below(5) == 0) {
      lo[1] = lo[0];
      hi[1] = hi[0];
    }
    std::vector<double> p(static_cast<std::size_t>(n)), mc(static_cast<std::size_t>(n));
    thompson_exact(lo, hi, p);
    const std::uint64_t mc_seed = gen.next();
    CAPTURE(mc_seed);
    Rng mc_rng(mc_seed);
    thompson_monte_carlo(lo, hi, mc, samples, mc_rng);
    CHECK(sum(mc) == doctest::Approx(1.0).epsilon(1e-12));
    CHECK(sum(p) == doctest::Approx(1.0).epsilon(1e-14));
    for (int k = 0; k < n; ++k) {
      CAPTURE(k);
      const double pk = p[static_cast<std::size_t>(k)];
      CAPTURE(pk);
      CAPTURE(mc[static_cast<std::size_t>(k)]);
      const double sigma = std::sqrt(std::max(pk * (1 - pk), 5.0 / samples) / samples);
      CHECK(std::fabs(pk - mc[static_cast<std::size_t>(k)]) <= 4.5 * sigma + 1e-9);
    }
  }
}

TEST_CASE("thompson: the Monte-Carlo oracle on point-mass ties and its draw count") {
  const std::uint64_t seed = 6;
  CAPTURE(seed);
  Rng rng(seed), copy(seed);
  std::vector<double> out(3);
  const std::vector<double> lo = {0.5, 0.5, 0.0}, hi = {0.5, 0.5, 1.0};
  thompson_monte_carlo(lo, hi, out, 100000, rng);
  CHECK(out[0] == out[1]);                                                 // exact ties always split evenly
  CHECK(out[0] + out[1] + out[2] == doctest::Approx(1.0).epsilon(1e-12));  // a tie counts once
  CHECK(std::fabs(out[0] - 0.25) < 5 * std::sqrt(0.25 * 0.75 / 100000));
  CHECK(std::fabs(out[2] - 0.5) < 5 * std::sqrt(0.25 / 100000));
  for (int i = 0; i < 100000 * 3; ++i) (void)copy.uniform();  // one uniform per interval per sample
  CHECK(subgoal::test::same_stream(rng, copy));
}

TEST_CASE("thompson: interval_half_width by hand (eqs. 12-13), nu = 0.05") {
  const double L = std::log(3.0 / 0.05);  // ln 60 = 4.0943445622...
  CHECK(L == doctest::Approx(4.0943445622221).epsilon(1e-12));
  // n = 0: sd = 0 and n is replaced by 1: mu = 3 ln(3/nu).
  CHECK(interval_half_width(0, 0, 0, 0.05) == doctest::Approx(3 * L).epsilon(1e-15));
  // n = 1 (one value 2): sd = 0 for n < 2: mu = 3 ln(3/nu) / 1.
  CHECK(interval_half_width(1, 2, 4, 0.05) == doctest::Approx(3 * L).epsilon(1e-15));
  // n = 2, values 1 and 3: S1 = 4, S2 = 10, sd^2 = (2*10 - 16)/(2*1) = 2;
  // mu = sqrt(2) sqrt(2 L / 2) + 3 L / 2 = sqrt(2 L) + 1.5 L.
  CHECK(interval_half_width(2, 4, 10, 0.05) == doctest::Approx(std::sqrt(2 * L) + 1.5 * L).epsilon(1e-14));
  // n = 5, values 1..5: S1 = 15, S2 = 55, sd^2 = (275 - 225)/20 = 2.5;
  // mu = sqrt(2.5) sqrt(2 L / 5) + 3 L / 5 = sqrt(L) + 0.6 L.
  CHECK(interval_half_width(5, 15, 55, 0.05) == doctest::Approx(std::sqrt(L) + 0.6 * L).epsilon(1e-14));
  // A negative radicand (S2 < S1^2 / n, as rounding can produce) gives sd = 0: mu = 3 L / 3.
  CHECK(interval_half_width(3, 3, 2.9, 0.05) == doctest::Approx(L).epsilon(1e-15));
  // Equal values: radicand 0 exactly.
  CHECK(interval_half_width(4, 8, 16, 0.05) == doctest::Approx(0.75 * L).epsilon(1e-15));
  // Another nu: ln(3 / (3/e)) = 1, so mu = sd sqrt(2/n) + 3/n; n = 6, sd^2 = 3: mu = 1 + 0.5.
  CHECK(interval_half_width(6, 6, 21, 3.0 / std::exp(1.0)) == doctest::Approx(1.5).epsilon(1e-14));
  // Smaller nu means wider intervals.
  CHECK(interval_half_width(5, 15, 55, 0.01) > interval_half_width(5, 15, 55, 0.05));
}

TEST_CASE("thompson: interval_half_width agrees with a two-pass sample sd on random histories") {
  const std::uint64_t seed = 515;
  CAPTURE(seed);
  Rng rng(seed);
  for (int trial = 0; trial < 500; ++trial) {
    CAPTURE(trial);
    const int n = 2 + rng.below(60);
    std::vector<double> v(static_cast<std::size_t>(n));
    double s1 = 0, s2 = 0, mean = 0;
    for (double& x : v) {
      x = 20 * rng.uniform() - 10;
      s1 += x;
      s2 += x * x;
      mean += x;
    }
    mean /= n;
    double ss = 0;
    for (double x : v) ss += (x - mean) * (x - mean);
    const double sd = std::sqrt(ss / (n - 1));
    const double L = std::log(3.0 / 0.05);
    const double expect = sd * std::sqrt(2 * L / n) + 3 * L / n;
    CHECK(interval_half_width(n, s1, s2, 0.05) == doctest::Approx(expect).epsilon(1e-9));
  }
}
