// Covering options and eigenoptions: extremes of a corridor, dense vs iterative on rooms.
#include <doctest/doctest.h>

#include "helpers.hpp"
#include "subgoal/baselines/laplacian_options.hpp"
#include "subgoal/error.hpp"

using namespace subgoal;
using namespace subgoal::baselines;

namespace {
constexpr std::string_view long_corridor =
    "###########\n"
    "#S.......G#\n"
    "###########\n";

/// The largest component of the undirected graph SARSA's experience reveals, with unit weights
/// (the graph the Laplacian sources build).
CompactGraph observed_unit_graph(const std::shared_ptr<const GridMap>& map, int episodes, std::uint64_t seed) {
  const auto experience = test::record_experience(map, episodes, seed);
  CompactGraph g = compact_graph(test::counts_of(experience, map->num_states()), GraphKind::undirected);
  std::fill(g.weights.begin(), g.weights.end(), 1.0);
  return induced_subgraph(g, largest_component(g));
}

}  // namespace

TEST_CASE("covering options: the ends of a corridor") {
  // The Fiedler vector of a path is cos(pi (i + 1/2) / n): monotone, extremes at the two ends.
  const auto map = test::parse_map(long_corridor);
  LaplacianOptionsConfig config;
  config.count = 1;
  LaplacianOptionsSource covering(test::context_for(map), config);
  test::feed_path(covering, {0, 1, 2, 3, 4, 5, 6, 7, 8}, true);
  CHECK(covering.subgoals() == SubgoalList{0, 8});
  CHECK(covering.scores()[0] == doctest::Approx(1.0));
  CHECK(covering.scores()[8] == doctest::Approx(1.0));
  CHECK(covering.scores()[4] == doctest::Approx(0.0).epsilon(1e-12));  // the middle of 9 cells

  LaplacianOptionsConfig eigen;
  eigen.family = LaplacianFamily::eigenoptions;
  eigen.count = 1;
  eigen.laplacian = LaplacianKind::unnormalized;  // the normalised vectors are damped at the ends
  LaplacianOptionsSource eigenoptions(test::context_for(map), eigen);
  test::feed_path(eigenoptions, {0, 1, 2, 3, 4, 5, 6, 7, 8}, true);
  CHECK(eigenoptions.subgoals() == SubgoalList{0, 8});
}

TEST_CASE("covering options: a tree, and the second option after joining the first pair") {
  // A spider with arms of 5, 3 and 2 cells around the centre 5: 0-1-2-3-4-5-6-7-8 and 5-9-10.
  // The Fiedler vector of a tree is monotone along paths away from its sign change, and the
  // two longest arms end in its extremes: the first option joins 0 and 8.
  std::vector<StateId> states(11);
  std::vector<WeightedEdge> edges;
  for (int i = 0; i < 11; ++i) states[static_cast<std::size_t>(i)] = i;
  for (int i = 0; i + 1 < 9; ++i) edges.push_back({i, i + 1, 1.0});
  edges.push_back({5, 9, 1.0});
  edges.push_back({9, 10, 1.0});
  const CompactGraph tree = make_compact_graph(11, states, edges, GraphKind::undirected);
  for (EigenMethod method : {EigenMethod::dense, EigenMethod::iterative}) {
    const auto pair = covering_options(tree, 1, LaplacianKind::unnormalized, method).pairs.at(0);
    CHECK(std::min(pair.first, pair.second) == 0);
    CHECK(std::max(pair.first, pair.second) == 8);
  }

  // Algorithm 1's loop: the second pair is the extremes of the Fiedler vector of the graph with
  // the first pair joined by an edge (an observed, asymmetric graph keeps lambda_2 simple).
  const auto map = test::parse_map(test::two_rooms_text);
  const CompactGraph g = observed_unit_graph(map, 10, 8);
  const CoveringOptions two = covering_options(g, 2, LaplacianKind::unnormalized, EigenMethod::dense);
  std::vector<WeightedEdge> joined;
  for (int u = 0; u < g.num_vertices(); ++u) {
    for (int v : g.neighbours(u)) {
      if (u < v) joined.push_back({g.states[static_cast<std::size_t>(u)], g.states[static_cast<std::size_t>(v)], 1.0});
    }
  }
  joined.push_back({g.states[static_cast<std::size_t>(two.pairs[0].first)],
                    g.states[static_cast<std::size_t>(two.pairs[0].second)], 1.0});
  const CompactGraph augmented = make_compact_graph(map->num_states(), g.states, joined, GraphKind::undirected);
  const EigenPairs f = laplacian_eigenpairs(augmented, 1, LaplacianKind::unnormalized, EigenMethod::dense);
  Eigen::Index lo = 0;
  Eigen::Index hi = 0;
  f.vectors.col(0).minCoeff(&lo);
  f.vectors.col(0).maxCoeff(&hi);
  CHECK(two.pairs[1] == std::pair<int, int>{static_cast<int>(lo), static_cast<int>(hi)});
  CHECK(two.pairs[1] != two.pairs[0]);
}

TEST_CASE("laplacian family: dense and iterative solvers give the same subgoals on rooms") {
  const auto map = test::parse_map(test::two_rooms_text);
  const CompactGraph g = observed_unit_graph(map, 20, 5);
  REQUIRE(g.num_vertices() > 50);
  for (LaplacianKind kind : {LaplacianKind::unnormalized, LaplacianKind::normalized}) {
    CHECK(covering_options(g, 3, kind, EigenMethod::dense).pairs ==
          covering_options(g, 3, kind, EigenMethod::iterative).pairs);
  }
}

TEST_CASE("laplacian family: detect=postprocess runs Otsu + NMS on the scores") {
  const auto map = test::parse_map(test::two_rooms_text);
  const auto experience = test::record_experience(map, 5, 2);
  const auto config =
      LaplacianOptionsConfig::from_params(LaplacianFamily::covering_options, {{"detect", "postprocess"}});
  LaplacianOptionsSource source(test::context_for(map), config);
  test::replay(source, experience);
  const Detection expected =
      detect_subgoals(source.scores(), map->cells(), map->rows(), map->cols(), source.postprocess());
  CHECK(source.subgoals() == expected.subgoals);
  CHECK(!source.extremes().empty());
}

TEST_CASE("laplacian family: parameters") {
  const auto c = LaplacianOptionsConfig::from_params(LaplacianFamily::eigenoptions, {{"eigenvectors", "3"}});
  CHECK(c.count == 3);
  CHECK(c.laplacian == LaplacianKind::normalized);
  CHECK(LaplacianOptionsConfig::from_params(LaplacianFamily::covering_options, {}).laplacian ==
        LaplacianKind::unnormalized);
  CHECK_THROWS_AS(LaplacianOptionsConfig::from_params(LaplacianFamily::covering_options, {{"eigenvectors", "3"}}),
                  ConfigError);
  CHECK_THROWS_AS(LaplacianOptionsConfig::from_params(LaplacianFamily::eigenoptions, {{"options", "3"}}), ConfigError);
  CHECK_THROWS_AS(LaplacianOptionsConfig::from_params(LaplacianFamily::covering_options, {{"options", "0"}}),
                  ConfigError);
}

TEST_CASE("laplacian options: dense, iterative and Spectra give identical subgoals on every room") {
  // Every built-in room, SARSA experience at p = 0.33 (seeds 1-2, 50 episodes; seed 3, 8
  // episodes for a partly observed graph); both families with their default parameters and the
  // other Laplacian; the subgoals after the last episode must be identical for the three
  // solvers (repeated eigenvalues - the symmetric rooms - and equal extremes included). The
  // subgoals depend only on the observed graph, so the experience is fed as one episode (one
  // solve per solver instead of one per episode).
  struct Run {
    std::uint64_t seed;
    int episodes;
  };
  for (const auto& room : benchmark_rooms()) {
    const auto map = std::make_shared<const GridMap>(load_benchmark_room(room.name));
    for (const Run run : {Run{1, 50}, Run{2, 50}, Run{3, 8}}) {
      const auto recorded = test::record_experience(map, run.episodes, run.seed);
      test::Experience experience{{recorded.front().start, recorded.front().epsilon, {}}};
      for (const auto& episode : recorded) {
        experience.front().steps.insert(experience.front().steps.end(), episode.steps.begin(), episode.steps.end());
      }
      for (LaplacianFamily family : {LaplacianFamily::covering_options, LaplacianFamily::eigenoptions}) {
        for (LaplacianKind kind : {LaplacianKind::unnormalized, LaplacianKind::normalized}) {
          std::vector<SubgoalList> found;
          for (EigenMethod method : {EigenMethod::dense, EigenMethod::iterative, EigenMethod::spectra}) {
            LaplacianOptionsConfig config = LaplacianOptionsConfig::from_params(family, {});
            config.laplacian = kind;
            config.method = method;
            LaplacianOptionsSource source(test::context_for(map, run.seed), config);
            test::replay(source, experience);
            found.push_back(source.subgoals());
          }
          INFO(room.name << ", seed " << run.seed << ", "
                         << (family == LaplacianFamily::eigenoptions ? "eigen" : "covering")
                         << (kind == LaplacianKind::normalized ? ", normalized" : ", unnormalized"));
          CHECK(!found[0].empty());
          CHECK(found[1] == found[0]);
          CHECK(found[2] == found[0]);
        }
      }
    }
  }
}
