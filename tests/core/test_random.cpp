// random.hpp: the reference random stream of docs/specification.md (xoshiro256** seeded through splitmix64).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <random>
#include <set>
#include <vector>

#include "subgoal/random.hpp"

using namespace subgoal;

namespace {

// An independent transcription of the published reference code (Vigna, xoshiro256starstar.c and
// splitmix64.c), written with plain functions over an array: the differential oracle.
struct NaiveXoshiro {
  std::uint64_t s[4];
  explicit NaiveXoshiro(std::uint64_t seed) {
    std::uint64_t x = seed;
    for (auto& w : s) {
      x += 0x9e3779b97f4a7c15ULL;
      std::uint64_t z = x;
      z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
      z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
      w = z ^ (z >> 31);
    }
  }
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t next() {
    const std::uint64_t result = rotl(s[1] * 5, 7) * 9;
    const std::uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
  }
};

}  // namespace

TEST_CASE("random: the first three outputs of seed 1 are the ones the specification states") {
  Rng rng(1);
  CHECK(rng.next() == 12966619160104079557ULL);
  CHECK(rng.next() == 9600361134598540522ULL);
  CHECK(rng.next() == 10590380919521690900ULL);
}

TEST_CASE("random: splitmix64 from state 0 gives the published first output") {
  // splitmix64.c with x = 0: the well-known first output 0xe220a8397b1dcdaf.
  std::uint64_t state = 0;
  CHECK(splitmix64(state) == 0xe220a8397b1dcdafULL);
  CHECK(state == 0x9e3779b97f4a7c15ULL);
}

TEST_CASE("random: Rng agrees with an independent xoshiro256** transcription") {
  for (std::uint64_t seed : {0ULL, 1ULL, 2ULL, 42ULL, 123456789ULL, 0xffffffffffffffffULL}) {
    CAPTURE(seed);
    Rng rng(seed);
    NaiveXoshiro ref(seed);
    for (int i = 0; i < 1000; ++i) {
      CAPTURE(i);
      REQUIRE(rng.next() == ref.next());
    }
  }
}

TEST_CASE("random: Rng is a uniform random bit generator, constexpr, and reseed equals construction") {
  static_assert(std::uniform_random_bit_generator<Rng>);
  static_assert(Rng(1).next() == 12966619160104079557ULL);
  Rng a(7);
  for (int i = 0; i < 10; ++i) a.next();
  a.reseed(99);
  Rng b(99);
  for (int i = 0; i < 100; ++i) REQUIRE(a.next() == b.next());
  // operator() is next()
  Rng c(5), d(5);
  CHECK(c() == d.next());
  // Works with the standard distributions.
  Rng e(3);
  std::uniform_int_distribution<int> dist(0, 9);
  for (int i = 0; i < 100; ++i) {
    const int v = dist(e);
    REQUIRE((v >= 0 && v <= 9));
  }
}

TEST_CASE("random: uniform() is (next() >> 11) * 2^-53, in the unit interval, with the right moments") {
  const std::uint64_t seed = 2024;
  CAPTURE(seed);
  Rng rng(seed), copy(seed);
  const int n = 200000;
  double sum = 0.0, sum2 = 0.0;
  double lo = 1.0, hi = 0.0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform();
    REQUIRE(u == static_cast<double>(copy.next() >> 11) / 9007199254740992.0);
    REQUIRE(u >= 0.0);
    REQUIRE(u < 1.0);
    sum += u;
    sum2 += u * u;
    lo = std::min(lo, u);
    hi = std::max(hi, u);
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  // Mean of U[0,1) is 1/2 with standard error sqrt(1/12 / n) ~ 6.5e-4; variance 1/12.
  CHECK(std::fabs(mean - 0.5) < 5 * std::sqrt(1.0 / 12.0 / n));
  CHECK(std::fabs(var - 1.0 / 12.0) < 0.002);
  CHECK(lo < 1e-4);
  CHECK(hi > 1.0 - 1e-4);
}

TEST_CASE("random: uniform() of the largest and smallest outputs stays below 1") {
  // The largest possible value is (2^53 - 1) / 2^53 < 1.
  CHECK(static_cast<double>(0xffffffffffffffffULL >> 11) * 0x1.0p-53 < 1.0);
}

TEST_CASE("random: below4() is the top two bits and uniform over {0,1,2,3}") {
  const std::uint64_t seed = 77;
  CAPTURE(seed);
  Rng rng(seed), copy(seed);
  const int n = 100000;
  int counts[4] = {0, 0, 0, 0};
  for (int i = 0; i < n; ++i) {
    const int v = rng.below4();
    REQUIRE(v == static_cast<int>(copy.next() >> 62));
    REQUIRE((v >= 0 && v < 4));
    ++counts[v];
  }
  for (int k = 0; k < 4; ++k) {
    CAPTURE(k);
    // binomial(n, 1/4): sd = sqrt(n * 3/16) ~ 137
    CHECK(std::abs(counts[k] - n / 4) < 5 * std::sqrt(n * 3.0 / 16.0));
  }
}

TEST_CASE("random: below(n) is floor(uniform() * n), in range and roughly uniform") {
  const std::uint64_t seed = 31337;
  CAPTURE(seed);
  for (int n : {1, 2, 3, 5, 7, 16, 100}) {
    CAPTURE(n);
    Rng rng(seed), copy(seed);
    std::vector<int> counts(static_cast<std::size_t>(n), 0);
    const int draws = 20000 * std::min(n, 5);
    for (int i = 0; i < draws; ++i) {
      const int v = rng.below(n);
      REQUIRE(v == static_cast<int>(std::floor(copy.uniform() * n)));
      REQUIRE(v >= 0);
      REQUIRE(v < n);
      ++counts[static_cast<std::size_t>(v)];
    }
    const double expect = static_cast<double>(draws) / n;
    const double sd = std::sqrt(draws * (1.0 / n) * (1.0 - 1.0 / n));
    for (int k = 0; k < n; ++k) {
      CAPTURE(k);
      CHECK(std::fabs(counts[static_cast<std::size_t>(k)] - expect) <= 5 * sd + 1e-9);
    }
  }
}

TEST_CASE("random: derive_seed gives distinct, deterministic seeds and distinct streams") {
  static_assert(derive_seed(1, 0) == derive_seed(1, 0));
  std::set<std::uint64_t> seeds;
  std::set<std::uint64_t> first_outputs;
  for (std::uint64_t base : {0ULL, 1ULL, 2ULL, 1000ULL}) {
    for (std::uint64_t stream = 0; stream < 1000; ++stream) {
      const std::uint64_t s = derive_seed(base, stream);
      CHECK(s != base);
      seeds.insert(s);
      Rng r(s);
      first_outputs.insert(r.next());
    }
  }
  CHECK(seeds.size() == 4000);
  CHECK(first_outputs.size() == 4000);
  // Neighbouring streams are not shifted copies of each other: the first 64 outputs of stream 0
  // and stream 1 share no value.
  Rng a(derive_seed(1, 0)), b(derive_seed(1, 1));
  std::set<std::uint64_t> from_a;
  for (int i = 0; i < 64; ++i) from_a.insert(a.next());
  for (int i = 0; i < 64; ++i) CHECK(from_a.count(b.next()) == 0);
  // Streams are roughly independent: the correlation of 10^4 paired uniforms is small.
  const std::uint64_t base = 5;
  CAPTURE(base);
  Rng x(derive_seed(base, 0)), y(derive_seed(base, 1));
  const int n = 10000;
  double sx = 0, sy = 0, sxy = 0, sxx = 0, syy = 0;
  for (int i = 0; i < n; ++i) {
    const double u = x.uniform(), v = y.uniform();
    sx += u;
    sy += v;
    sxy += u * v;
    sxx += u * u;
    syy += v * v;
  }
  const double corr = (sxy - sx * sy / n) / std::sqrt((sxx - sx * sx / n) * (syy - sy * sy / n));
  CHECK(std::fabs(corr) < 5.0 / std::sqrt(static_cast<double>(n)));
}
