// The spectral baselines at scale: the solvers' size limits give an error naming the limit (not an
// out-of-memory crash), and `recompute-every` of eigenoptions / covering options.
#include <doctest/doctest.h>

#include <numeric>
#include <string>
#include <vector>

#include "helpers.hpp"
#include "subgoal/baselines/laplacian_options.hpp"
#include "subgoal/baselines/spectral.hpp"
#include "subgoal/error.hpp"
#include "subgoal/experiment.hpp"
#include "subgoal/large_maps.hpp"

using namespace subgoal;
using namespace subgoal::baselines;

namespace {

// A path graph 0 - 1 - ... - (n-1), connected and undirected.
CompactGraph path_graph(int n) {
  std::vector<StateId> states(static_cast<std::size_t>(n));
  std::iota(states.begin(), states.end(), 0);
  std::vector<WeightedEdge> edges;
  edges.reserve(static_cast<std::size_t>(n));
  for (int v = 0; v + 1 < n; ++v) edges.push_back({v, v + 1, 1.0});
  return make_compact_graph(n, states, edges, GraphKind::undirected);
}

struct Run {
  std::vector<std::vector<double>> scores;
  std::vector<SubgoalList> extremes;
};

Run run_per_episode(LaplacianOptionsSource& source, const test::Experience& experience) {
  Run out;
  for (const auto& episode : experience) {
    test::replay(source, test::Experience{episode});
    out.scores.emplace_back(source.scores().begin(), source.scores().end());
    out.extremes.push_back(source.extremes());
  }
  return out;
}

}  // namespace

TEST_CASE("spectral scale: the dense solver refuses graphs above its limit, naming it") {
  const CompactGraph g = path_graph(dense_vertex_limit + 1);
  const std::string expected = "laplacian eigen-solve: the graph has " + std::to_string(dense_vertex_limit + 1) +
                               " vertices, more than the dense solver's limit of " + std::to_string(dense_vertex_limit);
  try {
    (void)laplacian_eigenpairs(g, 1, LaplacianKind::normalized, EigenMethod::dense);
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(std::string(e.what()).rfind(expected, 0) == 0);
  }
  // The sparse path solves the same graph (the Fiedler vector of a path is monotone).
  const EigenPairs pairs = laplacian_eigenpairs(g, 1, LaplacianKind::normalized, EigenMethod::spectra);
  CHECK(pairs.values[0] > 0.0);
  CHECK((pairs.vectors(0, 0) > 0.0) != (pairs.vectors(dense_vertex_limit, 0) > 0.0));
}

TEST_CASE("spectral scale: the sparse solvers refuse graphs above their limit, naming it") {
  const CompactGraph g = path_graph(sparse_vertex_limit + 1);
  const std::string expected = "more than the sparse solver's limit of " + std::to_string(sparse_vertex_limit);
  for (EigenMethod method : {EigenMethod::automatic, EigenMethod::spectra, EigenMethod::iterative}) {
    CHECK_THROWS_WITH_AS(canonical_laplacian_eigenpairs(g, 1, LaplacianKind::unnormalized, method),
                         doctest::Contains(expected.c_str()), Error);
  }
}

TEST_CASE("spectral scale: a source on a map beyond the dense limit reports the limit") {
  // 70 x 70 = 4900 observed states > 4096, eigen-solved densely because a test asked for it.
  const auto map = test::parse_map(test::open_grid_text(70, 70));
  LaplacianOptionsConfig config = LaplacianOptionsConfig::defaults(LaplacianFamily::eigenoptions);
  config.method = EigenMethod::dense;
  LaplacianOptionsSource source(test::context_for(map), config);
  CHECK_THROWS_WITH_AS(test::feed_all_moves(source), doctest::Contains("dense solver's limit of 4096"), Error);
}

TEST_CASE("spectral scale: a run that could observe more states than the solver takes is refused up front") {
  // observed_state_bound: episodes x (cap + 1), at most the map's states. 70 x 70 open map, 4900 states.
  const auto map = test::parse_map(test::open_grid_text(70, 70));
  DetectionRunConfig run;
  run.episodes = 3;
  run.max_steps = 9;
  CHECK(observed_state_bound(*map, run) == 30);
  run.episodes = 1000;
  CHECK(observed_state_bound(*map, run) == 4900);
  run.max_steps = 0;  // the map's cap (100 when it sets none)
  run.episodes = 2;
  CHECK(observed_state_bound(*map, run) == 2 * (default_episode_cap(*map) + 1));

  const auto big = std::make_shared<const GridMap>(load_large_map("open:501x500"));  // 250,500 states
  for (LaplacianFamily family : {LaplacianFamily::eigenoptions, LaplacianFamily::covering_options}) {
    LaplacianOptionsConfig config = LaplacianOptionsConfig::defaults(family);
    SourceContext context = test::context_for(big);
    context.max_observed_states = sparse_vertex_limit;  // at the limit: accepted
    CHECK_NOTHROW(LaplacianOptionsSource(context, config));
    context.max_observed_states = sparse_vertex_limit + 1;
    const std::string name = family == LaplacianFamily::eigenoptions ? "eigenoptions" : "covering-options";
    try {
      LaplacianOptionsSource refused(context, config);
      FAIL("no error");
    } catch (const ConfigError& e) {
      CHECK(e.parameter() == name);
      CHECK(std::string(e.what()) ==
            name +
                ": the run's experience can reach 250001 distinct states (of the map's 250500), more than the "
                "sparse eigen-solver's limit of 250000; use fewer episodes or steps per episode (--episodes, "
                "--max-steps), a shorter log or a smaller map");
    }
    config.method = EigenMethod::dense;
    context.max_observed_states = dense_vertex_limit + 1;
    CHECK_THROWS_WITH_AS(LaplacianOptionsSource(context, config),
                         doctest::Contains("dense eigen-solver's limit of 4096"), ConfigError);
    context.max_observed_states = 0;  // unknown (a replayed log): the solve checks the graph it gets
    CHECK_NOTHROW(LaplacianOptionsSource(context, config));
  }
}

TEST_CASE("spectral scale: recompute-every k solves only at episodes k, 2k, ...") {
  const auto map = test::parse_map(test::two_rooms_text);
  const auto experience = test::record_experience(map, 5, 21);
  for (LaplacianFamily family : {LaplacianFamily::eigenoptions, LaplacianFamily::covering_options}) {
    INFO("family " << (family == LaplacianFamily::eigenoptions ? "eigenoptions" : "covering-options"));
    const LaplacianOptionsConfig every = LaplacianOptionsConfig::defaults(family);
    LaplacianOptionsConfig second = every;
    second.recompute_every = 2;
    LaplacianOptionsSource reference(test::context_for(map), every);
    LaplacianOptionsSource sparse(test::context_for(map), second);
    const Run a = run_per_episode(reference, experience);
    const Run b = run_per_episode(sparse, experience);
    const std::vector<double> zeros(a.scores.front().size(), 0.0);
    for (std::size_t e = 0; e < a.scores.size(); ++e) {
      const int ended = static_cast<int>(e) + 1;
      INFO("after episode " << ended);
      if (ended % 2 == 0) {
        CHECK(b.scores[e] == a.scores[e]);
        CHECK(b.extremes[e] == a.extremes[e]);
      } else if (ended == 1) {
        CHECK(b.scores[e] == zeros);
        CHECK(b.extremes[e].empty());
      } else {
        CHECK(b.scores[e] == b.scores[e - 1]);
        CHECK(b.extremes[e] == b.extremes[e - 1]);
      }
    }
    CHECK(a.scores[0] != zeros);
  }
  CHECK(
      LaplacianOptionsConfig::from_params(LaplacianFamily::eigenoptions, {{"recompute-every", "3"}}).recompute_every ==
      3);
  CHECK_THROWS_WITH_AS(
      LaplacianOptionsConfig::from_params(LaplacianFamily::covering_options, {{"recompute-every", "0"}}),
      "covering-options.recompute-every: 0 is outside the allowed range [1, 1000000]", ConfigError);
}
