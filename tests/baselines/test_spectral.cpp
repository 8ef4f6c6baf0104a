// The Laplacian eigen-solver: analytic path-graph spectrum, dense vs iterative on observed graphs.
#include <doctest/doctest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <numbers>

#include "helpers.hpp"
#include "subgoal/baselines/spectral.hpp"

using namespace subgoal;
using namespace subgoal::baselines;

namespace {

CompactGraph path_graph(int n) {
  std::vector<StateId> states(static_cast<std::size_t>(n));
  std::vector<WeightedEdge> edges;
  for (int i = 0; i < n; ++i) {
    states[static_cast<std::size_t>(i)] = i;
    if (i + 1 < n) edges.push_back({i, i + 1, 1.0});
  }
  return make_compact_graph(n, states, edges, GraphKind::undirected);
}

CompactGraph observed_graph(std::string_view text, int episodes, std::uint64_t seed, int max_steps = 0) {
  const auto map = test::parse_map(text);
  const auto experience = test::record_experience(map, episodes, seed, 0.33, max_steps);
  const TransitionCounts counts = test::counts_of(experience, map->num_states());
  const CompactGraph all = compact_graph(counts, GraphKind::undirected);
  return induced_subgraph(all, largest_component(all));
}

// Dense and iterative (or Spectra) agree: eigenvalues to 1e-9 (relative), vectors up to sign to 1e-7.
void check_methods_agree(const CompactGraph& g, int count, LaplacianKind kind,
                         EigenMethod method = EigenMethod::iterative) {
  const EigenPairs dense = laplacian_eigenpairs(g, count, kind, EigenMethod::dense);
  const EigenPairs iterative = laplacian_eigenpairs(g, count, kind, method);
  INFO("n = " << g.num_vertices() << ", iterations " << iterative.iterations);
  CHECK(iterative.iterations > 0);
  for (int i = 0; i < count; ++i) {
    CHECK(iterative.values[i] == doctest::Approx(dense.values[i]).epsilon(1e-9));
    // Only simple eigenvalues have a unique eigenvector.
    const bool simple = (i == 0 || dense.values[i] - dense.values[i - 1] > 1e-6) &&
                        (i + 1 == count || dense.values[i + 1] - dense.values[i] > 1e-6);
    if (simple) CHECK(std::abs(dense.vectors.col(i).dot(iterative.vectors.col(i))) > 1.0 - 1e-7);
  }
}

}  // namespace

TEST_CASE("spectral: path graph, analytic spectrum and Fiedler vector") {
  // L = D - A of the path P_n: lambda_k = 2 - 2 cos(pi k / n), Fiedler vector cos(pi (i + 1/2) / n).
  const int n = 12;
  const CompactGraph g = path_graph(n);
  for (EigenMethod method : {EigenMethod::dense, EigenMethod::iterative}) {
    const EigenPairs pairs = laplacian_eigenpairs(g, 3, LaplacianKind::unnormalized, method);
    for (int k = 1; k <= 3; ++k) {
      CHECK(pairs.values[k - 1] == doctest::Approx(2.0 - 2.0 * std::cos(std::numbers::pi * k / n)).epsilon(1e-10));
    }
    Eigen::VectorXd expected(n);
    for (int i = 0; i < n; ++i) expected[i] = std::cos(std::numbers::pi * (i + 0.5) / n);
    expected.normalize();
    CHECK(std::abs(expected.dot(pairs.vectors.col(0))) > 1.0 - 1e-10);
    // Sign convention: the entry of largest magnitude is positive (ties: the lowest index).
    CHECK(pairs.vectors(0, 0) > 0.0);
  }
}

TEST_CASE("spectral: generalised vectors solve (D - W) y = lambda D y") {
  const CompactGraph g = observed_graph(test::two_rooms_text, 8, 3);
  const Eigen::VectorXd d = weighted_degrees(g);
  const EigenPairs pairs = laplacian_eigenpairs(g, 2, LaplacianKind::normalized);
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(g.num_vertices(), g.num_vertices());
  for (int u = 0; u < g.num_vertices(); ++u) {
    const auto nb = g.neighbours(u);
    const auto wt = g.neighbour_weights(u);
    for (std::size_t k = 0; k < nb.size(); ++k) w(u, nb[k]) = wt[k];
  }
  const Eigen::MatrixXd lap = Eigen::MatrixXd(d.asDiagonal()) - w;
  for (int i = 0; i < 2; ++i) {
    const Eigen::VectorXd y = pairs.generalized(i, d);
    CHECK((lap * y - pairs.values[i] * d.cwiseProduct(y)).norm() < 1e-9 * d.maxCoeff());
    CHECK(std::abs(y.dot(d)) < 1e-9 * d.sum());  // D-orthogonal to the constant vector
  }
}

TEST_CASE("spectral: dense and iterative agree on observed graphs") {
  const std::string rect = test::open_grid_text(15, 25);  // a rectangle: simple lambda_2
  const CompactGraph rooms = observed_graph(test::two_rooms_text, 20, 1);
  const CompactGraph grid = observed_graph(rect, 20, 2, 200);
  REQUIRE(rooms.num_vertices() > 60);
  REQUIRE(grid.num_vertices() > 150);
  for (LaplacianKind kind : {LaplacianKind::unnormalized, LaplacianKind::normalized}) {
    check_methods_agree(rooms, 4, kind);
    check_methods_agree(grid, 4, kind);
    check_methods_agree(rooms, 4, kind, EigenMethod::spectra);
    check_methods_agree(grid, 4, kind, EigenMethod::spectra);
  }
}

TEST_CASE("spectral: repeated eigenvalues get the same basis from every solver") {
  // A 7 x 7 open grid (every move once): L's lambda_2 = lambda_3 (the two axes), and further
  // repeated pairs. The canonical basis depends on the eigenspace only, so dense, iterative and
  // Spectra vectors agree entry by entry (not only up to rotation), with the same signs.
  std::vector<StateId> states;
  std::vector<WeightedEdge> edges;
  const int side = 7;
  for (int r = 0; r < side; ++r) {
    for (int c = 0; c < side; ++c) {
      const int v = r * side + c;
      states.push_back(v);
      if (c + 1 < side) edges.push_back({v, v + 1, 1.0});
      if (r + 1 < side) edges.push_back({v, v + side, 1.0});
    }
  }
  const CompactGraph grid = make_compact_graph(side * side, states, edges, GraphKind::undirected);
  for (LaplacianKind kind : {LaplacianKind::unnormalized, LaplacianKind::normalized}) {
    const EigenPairs dense = canonical_laplacian_eigenpairs(grid, 5, kind, EigenMethod::dense);
    CHECK(dense.values[1] - dense.values[0] < 1e-12);  // lambda_2 = lambda_3
    // The plain solvers return some rotation of the pair; the canonical one's first vector has its
    // largest entry at the pivot, the lowest-index state of largest projector diagonal.
    for (EigenMethod method : {EigenMethod::iterative, EigenMethod::spectra}) {
      const EigenPairs other = canonical_laplacian_eigenpairs(grid, 5, kind, method);
      for (int i = 0; i < 5; ++i) {
        INFO("kind " << static_cast<int>(kind) << ", method " << static_cast<int>(method) << ", vector " << i);
        CHECK((dense.vectors.col(i) - other.vectors.col(i)).cwiseAbs().maxCoeff() < 1e-7);
        CHECK(other.values[i] == doctest::Approx(dense.values[i]).epsilon(1e-9));
      }
    }
    // Still eigenvectors, orthonormal.
    const Eigen::MatrixXd gram = dense.vectors.transpose() * dense.vectors;
    CHECK((gram - Eigen::MatrixXd::Identity(5, 5)).cwiseAbs().maxCoeff() < 1e-10);
  }
}

TEST_CASE("spectral: Spectra reproduces the path-graph spectrum") {
  const int n = 30;
  const CompactGraph g = path_graph(n);
  const EigenPairs pairs = laplacian_eigenpairs(g, 3, LaplacianKind::unnormalized, EigenMethod::spectra);
  for (int k = 1; k <= 3; ++k) {
    CHECK(pairs.values[k - 1] == doctest::Approx(2.0 - 2.0 * std::cos(std::numbers::pi * k / n)).epsilon(1e-10));
  }
}

TEST_CASE("spectral: preconditions") {
  const CompactGraph g = path_graph(3);
  CHECK_THROWS_AS(laplacian_eigenpairs(g, 3, LaplacianKind::unnormalized), std::invalid_argument);
  CompactGraph d = g;
  d.kind = GraphKind::directed;
  CHECK_THROWS_AS(laplacian_eigenpairs(d, 1, LaplacianKind::unnormalized), std::invalid_argument);
}
