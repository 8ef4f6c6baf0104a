// postprocess.hpp: Otsu's threshold over distinct values, non-maximum suppression (literal local
// maximum and greedy), and their composition detect_subgoals.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <vector>

#include "core_test_helpers.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/error.hpp"
#include "subgoal/postprocess.hpp"

using namespace subgoal;

namespace {

__extension__ typedef __int128 i128;

std::optional<double> otsu(const std::vector<double>& v) { return otsu_threshold(v); }

// Naive O(n^2) Otsu over the distinct values, exact for integer inputs: for each candidate t (every
// distinct value but the largest) rescan all values, score (S0 N1 - S1 N0)^2 / (N0 N1) (the
// between-class variance times n^2), compare by cross-multiplication, keep the first maximum.
std::optional<double> naive_otsu_integer(const std::vector<long long>& v) {
  std::vector<long long> distinct(v);
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  if (distinct.size() < 2) return std::nullopt;
  i128 best_num = -1, best_den = 1;
  long long best_t = 0;
  for (std::size_t i = 0; i + 1 < distinct.size(); ++i) {
    const long long t = distinct[i];
    i128 s0 = 0, s1 = 0, n0 = 0, n1 = 0;
    for (long long x : v) {
      if (x <= t) {
        s0 += x;
        ++n0;
      } else {
        s1 += x;
        ++n1;
      }
    }
    const i128 a = s0 * n1 - s1 * n0;
    const i128 num = a * a, den = n0 * n1;
    if (best_num < 0 || num * best_den > best_num * den) {
      best_num = num;
      best_den = den;
      best_t = t;
    }
  }
  return static_cast<double>(best_t);
}

// Naive real-valued Otsu: the between-class variance w0 w1 (mu0 - mu1)^2 per candidate, in long
// double. Returns the arg max and the whole score table (for near-tie handling).
struct RealOtsu {
  std::optional<double> t;
  std::vector<std::pair<double, long double>> scores;  // (candidate, score)
};
RealOtsu naive_otsu_real(const std::vector<double>& v) {
  RealOtsu r;
  std::vector<double> distinct(v);
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  if (distinct.size() < 2) return r;
  long double best = -1;
  for (std::size_t i = 0; i + 1 < distinct.size(); ++i) {
    const double t = distinct[i];
    long double s0 = 0, s1 = 0, n0 = 0, n1 = 0;
    for (double x : v) {
      if (x <= t) {
        s0 += x;
        n0 += 1;
      } else {
        s1 += x;
        n1 += 1;
      }
    }
    const long double n = n0 + n1;
    const long double score = (n0 / n) * (n1 / n) * (s0 / n0 - s1 / n1) * (s0 / n0 - s1 / n1);
    r.scores.emplace_back(t, score);
    if (score > best) {
      best = score;
      r.t = t;
    }
  }
  return r;
}

// Cells of a 1 x n strip: state k at (0, k).
std::vector<Cell> strip(int n) {
  std::vector<Cell> cells;
  for (int k = 0; k < n; ++k) cells.push_back({0, k});
  return cells;
}

SubgoalList nms_strip(const std::vector<double>& scores, int radius, NmsMode mode = NmsMode::local_maximum) {
  const auto cells = strip(static_cast<int>(scores.size()));
  return non_maximum_suppression(scores, cells, 1, static_cast<int>(scores.size()), radius, mode);
}

// Naive NMS over all pairs (Chebyshev distance <= r).
SubgoalList naive_local_max(const std::vector<double>& scores, const std::vector<Cell>& cells, int r) {
  SubgoalList out;
  for (std::size_t s = 0; s < scores.size(); ++s) {
    if (!(scores[s] > 0)) continue;
    bool keep = true;
    for (std::size_t t = 0; t < scores.size() && keep; ++t) {
      if (t == s || chebyshev(cells[s], cells[t]) > r) continue;
      if (scores[t] > scores[s] || (scores[t] == scores[s] && t < s)) keep = false;
    }
    if (keep) out.push_back(static_cast<StateId>(s));
  }
  return out;
}
SubgoalList naive_greedy(const std::vector<double>& scores, const std::vector<Cell>& cells, int r) {
  std::vector<std::size_t> order(scores.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return scores[a] != scores[b] ? scores[a] > scores[b] : a < b; });
  SubgoalList kept;
  for (std::size_t s : order) {
    if (!(scores[s] > 0)) continue;
    bool free = true;
    for (StateId k : kept) free = free && chebyshev(cells[s], cells[static_cast<std::size_t>(k)]) > r;
    if (free) kept.push_back(static_cast<StateId>(s));
  }
  std::sort(kept.begin(), kept.end());
  return kept;
}

}  // namespace

TEST_CASE("otsu: hand-computed thresholds") {
  // {0,0,0,10}: a single candidate t = 0.
  CHECK(otsu({0, 0, 0, 10}) == 0.0);
  // {3, 7}: the smaller value.
  CHECK(otsu({7, 3}) == 3.0);
  // {1,2,3,4}: score (S0 N1 - S1 N0)^2 / (N0 N1):
  //   t=1: (1*3 - 9*1)^2 / 3 = 12;  t=2: (3*2 - 7*2)^2 / 4 = 16;  t=3: (6*1 - 4*3)^2 / 3 = 12.
  CHECK(otsu({4, 1, 3, 2}) == 2.0);
  // {0 x97, 1, 1, 50}: t=0: (0 - 52*97)^2 / (97*3) = 87429.3;  t=1: (2*1 - 50*99)^2 / 99 = 247300.0.
  std::vector<double> v(97, 0.0);
  v.insert(v.end(), {1, 1, 50});
  CHECK(otsu(v) == 1.0);
  // Real values {-1.5, -1.5, 0.25, 3.75}: t=-1.5: (-3*2 - 4*2)^2/4 = 49;  t=0.25: (-2.75 - 3.75*3)^2/3 = 65.3.
  CHECK(otsu({-1.5, 3.75, -1.5, 0.25}) == 0.25);
  // A typical model-change map: 90 zeros, five 1s, three 2s, two 10s -> the 10s stand out (t = 2).
  std::vector<double> mc(90, 0.0);
  mc.insert(mc.end(), {1, 1, 1, 1, 1, 2, 2, 2, 10, 10});
  CHECK(otsu(mc) == 2.0);
}

TEST_CASE("otsu: ties go to the smallest threshold") {
  // {0,0,1,1,2,2}: t=0: (0*4 - 6*2)^2 / 8 = 18;  t=1: (2*2 - 4*4)^2 / 8 = 18 -> t = 0.
  CHECK(otsu({0, 0, 1, 1, 2, 2}) == 0.0);
  // {0,2,4}: t=0: (0 - 6)^2 / 2 = 18;  t=2: (2*1 - 4*2)^2 / 2 = 18 -> t = 0.
  CHECK(otsu({4, 2, 0}) == 0.0);
  // Symmetric five-level map {0,1,2,3,4}: t=1 and t=2 tie (score 37.5 each) -> 1.
  CHECK(otsu({0, 1, 2, 3, 4}) == 1.0);
  // Real-valued dyadic tie {0, 0.5, 1}: both candidates score 1.125 exactly -> 0.
  CHECK(otsu({0.0, 0.5, 1.0}) == 0.0);
}

TEST_CASE("otsu: fewer than two distinct values has no threshold, non-finite input throws") {
  CHECK_FALSE(otsu({}).has_value());
  CHECK_FALSE(otsu({7}).has_value());
  CHECK_FALSE(otsu({5, 5, 5}).has_value());
  CHECK_FALSE(otsu(std::vector<double>(101, 0.0)).has_value());
  CHECK_THROWS_AS((void)otsu({0, 1, std::nan("")}), std::invalid_argument);
  CHECK_THROWS_AS((void)otsu({0, 1, INFINITY}), std::invalid_argument);
}

TEST_CASE("otsu: differential test against a naive O(n^2) exact implementation on random integer maps") {
  const std::uint64_t seed = 2023;
  CAPTURE(seed);
  Rng rng(seed);
  int with_threshold = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    CAPTURE(trial);
    const int n = 1 + rng.below(150);
    const int kind = rng.below(4);
    std::vector<long long> v(static_cast<std::size_t>(n));
    for (auto& x : v) {
      switch (kind) {
        case 0:
          x = rng.below(3);
          break;  // few levels, many ties
        case 1:
          x = rng.below(10) < 7 ? 0 : 1 + rng.below(40);
          break;  // sparse model-change map
        case 2: {
          int k = 0;
          while (rng.uniform() < 0.6) ++k;
          x = k;
          break;
        }  // geometric tail
        default:
          x = rng.below(2001) - 1000;
          break;  // signed, wide
      }
    }
    const std::vector<double> d(v.begin(), v.end());
    CAPTURE(n);
    CAPTURE(kind);
    const auto want = naive_otsu_integer(v);
    const auto got = otsu(d);
    REQUIRE(got.has_value() == want.has_value());
    if (got) {
      ++with_threshold;
      REQUIRE(*got == *want);
    }
  }
  CHECK(with_threshold > 2500);
}

TEST_CASE("otsu: differential test against a naive implementation on random real maps") {
  const std::uint64_t seed = 777;
  CAPTURE(seed);
  Rng rng(seed);
  int exact_agree = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    CAPTURE(trial);
    const int n = 2 + rng.below(120);
    std::vector<double> v(static_cast<std::size_t>(n));
    for (auto& x : v) x = rng.below(4) == 0 ? 0.0 : std::exp(3 * rng.uniform()) - 1.0;
    const auto got = otsu(v);
    const RealOtsu want = naive_otsu_real(v);
    REQUIRE(got.has_value() == want.t.has_value());
    if (!got) continue;
    // The library's threshold attains the naive maximum (up to rounding of the two formulas).
    long double best = 0, mine = -1;
    for (const auto& [t, s] : want.scores) {
      best = std::max(best, s);
      if (t == *got) mine = s;
    }
    REQUIRE(mine >= 0);  // it is one of the candidates
    CHECK(mine >= best * (1 - 1e-12L));
    exact_agree += *got == *want.t;
  }
  CHECK(exact_agree >= 995);  // near-ties within 1e-12 are the only allowed disagreements
}

TEST_CASE("otsu: invariant under order, integer shifts and power-of-two scaling (both arithmetic paths)") {
  const std::uint64_t seed = 5150;
  CAPTURE(seed);
  Rng rng(seed);
  for (int trial = 0; trial < 500; ++trial) {
    CAPTURE(trial);
    const int n = 2 + rng.below(100);
    std::vector<double> v(static_cast<std::size_t>(n));
    for (auto& x : v) x = static_cast<double>(rng.below(4) == 0 ? rng.below(30) : rng.below(3));
    const auto t = otsu(v);
    std::vector<double> shuffled(v);
    for (std::size_t i = shuffled.size(); i > 1; --i)
      std::swap(shuffled[i - 1], shuffled[static_cast<std::size_t>(rng.below(static_cast<int>(i)))]);
    CHECK(otsu(shuffled) == t);
    std::vector<double> shifted(v), scaled(v), huge(v);
    for (auto& x : shifted) x += 17;
    for (auto& x : scaled) x *= 0.25;  // not integral: the long double path
    for (auto& x : huge) x *= 0x1p45;  // integral but too large for the 128-bit path
    if (t) {
      CHECK(otsu(shifted) == *t + 17);
      CHECK(otsu(scaled) == *t * 0.25);
      CHECK(otsu(huge) == *t * 0x1p45);
    } else {
      CHECK_FALSE(otsu(shifted).has_value());
    }
  }
}

TEST_CASE("nms: literal local maximum vs greedy on hand-made strips") {
  // A peak and a lone positive: both keep {2, 5}.
  CHECK(nms_strip({0, 3, 5, 4, 0, 2, 0}, 1) == SubgoalList{2, 5});
  CHECK(nms_strip({0, 3, 5, 4, 0, 2, 0}, 1, NmsMode::greedy) == SubgoalList{2, 5});
  // A slope 1, 2, 3: the local-maximum test keeps only the top (cell 0 is suppressed by cell 1,
  // which is itself suppressed: a suppressed cell still suppresses). Greedy keeps 2, blocks 1,
  // and then keeps 0 because no *kept* cell is within radius 1.
  CHECK(nms_strip({1, 2, 3}, 1) == SubgoalList{2});
  CHECK(nms_strip({1, 2, 3}, 1, NmsMode::greedy) == SubgoalList{0, 2});
  // A plateau 4, 4, 4: the lower id wins; the others are suppressed (2 by 1, 3 by 2).
  CHECK(nms_strip({0, 4, 4, 4, 0}, 1) == SubgoalList{1});
  CHECK(nms_strip({0, 4, 4, 4, 0}, 1, NmsMode::greedy) == SubgoalList{1, 3});
  // Zero and negative scores are never subgoals.
  CHECK(nms_strip({0, -1, 0, -5}, 1).empty());
  CHECK(nms_strip({0, -1, 0, -5}, 1, NmsMode::greedy).empty());
  CHECK(nms_strip({}, 1).empty());
}

TEST_CASE("nms: radius 0, 1, 2 and 3") {
  const std::vector<double> s = {1, 0, 0, 2, 0, 0, 1};
  // Radius 0: every positive cell is its own neighbourhood.
  CHECK(nms_strip(s, 0) == SubgoalList{0, 3, 6});
  CHECK(nms_strip({1, 2, 3}, 0) == SubgoalList{0, 1, 2});
  CHECK(nms_strip({4, 4}, 0) == SubgoalList{0, 1});
  // Radius 1 and 2: the 1s are three cells from the 2.
  CHECK(nms_strip(s, 1) == SubgoalList{0, 3, 6});
  CHECK(nms_strip(s, 2) == SubgoalList{0, 3, 6});
  // Radius 3: the 2 suppresses both.
  CHECK(nms_strip(s, 3) == SubgoalList{3});
  CHECK(nms_strip(s, 3, NmsMode::greedy) == SubgoalList{3});
  // Radius 2 on a slope 1, 2, 3, 4, 5: local maximum keeps the top only; greedy keeps 4, blocks 3
  // and 2, then keeps 1 (three cells from 4) and blocks 0.
  CHECK(nms_strip({1, 2, 3, 4, 5}, 2) == SubgoalList{4});
  CHECK(nms_strip({1, 2, 3, 4, 5}, 2, NmsMode::greedy) == SubgoalList{1, 4});
}

TEST_CASE("nms: 2-D neighbourhoods are Chebyshev squares, walls ignored") {
  // 3x3 grid, all free, row-major ids.
  std::vector<Cell> grid;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) grid.push_back({r, c});
  // Equal scores at (0,0) and (1,1) (diagonal neighbours): the lower id (0) wins.
  std::vector<double> s(9, 0.0);
  s[0] = 5;
  s[4] = 5;
  CHECK(non_maximum_suppression(s, grid, 3, 3, 1) == SubgoalList{0});
  // Opposite corners are two apart: both kept at radius 1, one at radius 2.
  std::fill(s.begin(), s.end(), 0.0);
  s[0] = 5;
  s[8] = 3;
  CHECK(non_maximum_suppression(s, grid, 3, 3, 1) == SubgoalList{0, 8});
  CHECK(non_maximum_suppression(s, grid, 3, 3, 2) == SubgoalList{0});
  // Walls: in two-rooms, (3,5) and (3,7) lie on either side of the wall column 6; at radius 2 the
  // larger one suppresses the other through the wall.
  const GridMap m = load_benchmark_room("two-rooms");
  std::vector<double> sc(static_cast<std::size_t>(m.num_states()), 0.0);
  sc[static_cast<std::size_t>(subgoal::test::id(m, 3, 5))] = 2;
  sc[static_cast<std::size_t>(subgoal::test::id(m, 3, 7))] = 3;
  CHECK(non_maximum_suppression(sc, m.cells(), m.rows(), m.cols(), 2) == SubgoalList{subgoal::test::id(m, 3, 7)});
  CHECK(non_maximum_suppression(sc, m.cells(), m.rows(), m.cols(), 1).size() == 2);
}

TEST_CASE("nms: differential test against naive all-pairs NMS on random maps") {
  const std::uint64_t seed = 606;
  CAPTURE(seed);
  Rng rng(seed);
  for (const char* name : {"two-rooms", "four-rooms", "nine-rooms"}) {
    const GridMap m = load_benchmark_room(name);
    const std::vector<Cell> cells(m.cells().begin(), m.cells().end());
    for (int trial = 0; trial < 150; ++trial) {
      CAPTURE(name);
      CAPTURE(trial);
      std::vector<double> s(cells.size());
      const int levels = 1 + rng.below(6);
      for (auto& x : s) x = rng.below(3) == 0 ? static_cast<double>(rng.below(levels + 1)) : 0.0;
      for (int r = 0; r <= 3; ++r) {
        CAPTURE(r);
        CHECK(non_maximum_suppression(s, cells, m.rows(), m.cols(), r) == naive_local_max(s, cells, r));
        CHECK(non_maximum_suppression(s, cells, m.rows(), m.cols(), r, NmsMode::greedy) == naive_greedy(s, cells, r));
      }
    }
  }
}

TEST_CASE("nms: argument checks and mode names") {
  const auto cells = strip(3);
  CHECK_THROWS_AS((void)non_maximum_suppression(std::vector<double>{1, 2}, cells, 1, 3, 1), std::invalid_argument);
  CHECK_THROWS_AS((void)non_maximum_suppression(std::vector<double>{1, 2, 3}, cells, 1, 3, -1), std::invalid_argument);
  CHECK_THROWS_AS((void)non_maximum_suppression(std::vector<double>{1, 2, 3}, cells, 1, 2, 1), std::invalid_argument);
  CHECK(parse_nms_mode("local-max") == NmsMode::local_maximum);
  CHECK(parse_nms_mode("greedy") == NmsMode::greedy);
  try {
    (void)parse_nms_mode("soft");
    FAIL("no error");
  } catch (const ConfigError& e) {
    CHECK(e.parameter() == "nms");
  }
  PostprocessConfig bad;
  bad.nms_radius = -1;
  CHECK_THROWS_AS(bad.validate(), ConfigError);
}

TEST_CASE("detect_subgoals: Otsu, then score = MC if MC > t, then NMS") {
  const auto cells = strip(10);
  PostprocessConfig cfg;
  // Scores 0 x7, 1, 5, 6 (as placed): t=0: (0 - 12*7)^2/21 = 336; t=1: (1*2 - 11*8)^2/16 = 462.25;
  // t=5: (6*1 - 6*9)^2/9 = 256 -> t = 1. The 1 is cleared; 5 and 6 are neighbours and 6 wins.
  const std::vector<double> s = {0, 0, 0, 1, 0, 0, 5, 6, 0, 0};
  Detection d = detect_subgoals(s, cells, 1, 10, cfg);
  REQUIRE(d.threshold.has_value());
  CHECK(*d.threshold == 1.0);
  CHECK(d.subgoals == SubgoalList{7});
  // Without Otsu: NMS on the raw positive scores, no threshold.
  cfg.use_otsu = false;
  d = detect_subgoals(s, cells, 1, 10, cfg);
  CHECK_FALSE(d.threshold.has_value());
  CHECK(d.subgoals == SubgoalList{3, 7});
  // Radius 0 keeps 5 and 6 separately.
  cfg.use_otsu = true;
  cfg.nms_radius = 0;
  CHECK(detect_subgoals(s, cells, 1, 10, cfg).subgoals == SubgoalList{6, 7});
  // A single distinct value: no threshold, no subgoals (even if positive).
  cfg.nms_radius = 1;
  d = detect_subgoals(std::vector<double>(10, 3.0), cells, 1, 10, cfg);
  CHECK_FALSE(d.threshold.has_value());
  CHECK(d.subgoals.empty());
  // Greedy mode through the config, on a slope above the threshold. Scores 0 x7, 2, 3, 4:
  // t=0: (0 - 9*7)^2/21 = 189; t=2: (2*2 - 7*8)^2/16 = 169; t=3: (5 - 4*9)^2/9 = 106.8 -> t = 0.
  // Local maximum keeps 8 only; greedy keeps 8, blocks 7, keeps 6.
  const std::vector<double> slope = {0, 0, 0, 0, 0, 0, 2, 3, 4, 0};
  REQUIRE(otsu(slope) == 0.0);
  CHECK(detect_subgoals(slope, cells, 1, 10, cfg).subgoals == SubgoalList{8});
  cfg.nms = NmsMode::greedy;
  CHECK(detect_subgoals(slope, cells, 1, 10, cfg).subgoals == SubgoalList{6, 8});
}
