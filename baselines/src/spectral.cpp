#include "subgoal/baselines/spectral.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "subgoal/random.hpp"

namespace subgoal::baselines {

namespace {

using Sparse = Eigen::SparseMatrix<double>;

// The symmetric Laplacian M (L or L_sym) as a sparse matrix, and its trivial unit eigenvector.
struct Problem {
  Sparse m;
  Eigen::VectorXd trivial;
  double spectral_bound = 2.0;  // an upper bound on lambda_max
};

Problem build_problem(const CompactGraph& g, LaplacianKind kind) {
  const int n = g.num_vertices();
  const Eigen::VectorXd deg = weighted_degrees(g);
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(static_cast<std::size_t>(g.num_arcs() + n));
  Problem p;
  if (kind == LaplacianKind::unnormalized) {
    for (int u = 0; u < n; ++u) {
      triplets.emplace_back(u, u, deg[u]);
      const auto nb = g.neighbours(u);
      const auto w = g.neighbour_weights(u);
      for (std::size_t k = 0; k < nb.size(); ++k) triplets.emplace_back(u, nb[k], -w[k]);
    }
    p.trivial = Eigen::VectorXd::Constant(n, 1.0 / std::sqrt(static_cast<double>(n)));
    p.spectral_bound = 2.0 * deg.maxCoeff();
  } else {
    const Eigen::VectorXd inv_sqrt = deg.cwiseSqrt().cwiseInverse();
    for (int u = 0; u < n; ++u) {
      triplets.emplace_back(u, u, 1.0);
      const auto nb = g.neighbours(u);
      const auto w = g.neighbour_weights(u);
      for (std::size_t k = 0; k < nb.size(); ++k) {
        triplets.emplace_back(u, nb[k], -w[k] * inv_sqrt[u] * inv_sqrt[nb[k]]);
      }
    }
    p.trivial = deg.cwiseSqrt();
    p.trivial.normalize();
    p.spectral_bound = 2.0;
  }
  p.m.resize(n, n);
  p.m.setFromTriplets(triplets.begin(), triplets.end());
  return p;
}

// The sign that makes the entry of largest magnitude positive; entries within a relative 1e-9 of
// the largest count as equal and the lowest index among them decides, so that rounding noise
// between mirror-image entries (a path's two ends) cannot flip the sign.
void normalise_signs(Eigen::MatrixXd& vectors) {
  for (Eigen::Index c = 0; c < vectors.cols(); ++c) {
    const double largest = vectors.col(c).cwiseAbs().maxCoeff();
    Eigen::Index first = 0;
    while (std::abs(vectors(first, c)) < largest * (1.0 - 1e-9)) ++first;
    if (vectors(first, c) < 0.0) vectors.col(c) = -vectors.col(c);
  }
}

EigenPairs solve_dense(const Problem& p, int count) {
  const Eigen::MatrixXd dense(p.m);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(dense);
  if (solver.info() != Eigen::Success) throw std::runtime_error("laplacian_eigenpairs: dense solver failed");
  EigenPairs out;
  // Index 0 is the trivial pair of a connected graph.
  out.values = solver.eigenvalues().segment(1, count);
  out.vectors = solver.eigenvectors().middleCols(1, count);
  return out;
}

// Thin orthonormal basis of the columns of x (Householder QR, deterministic).
Eigen::MatrixXd orthonormal_basis(const Eigen::MatrixXd& x) {
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(x);
  return qr.householderQ() * Eigen::MatrixXd::Identity(x.rows(), x.cols());
}

EigenPairs solve_iterative(const Problem& p, int count, double shift) {
  const Eigen::Index n = p.m.rows();
  // A block wider than the wanted pairs speeds convergence: the rate is
  // (lambda_count + sigma) / (lambda_{block+1} + sigma).
  const Eigen::Index block = std::min<Eigen::Index>(2 * count + 4, n - 1);
  Sparse shifted = p.m;
  for (Eigen::Index i = 0; i < n; ++i) shifted.coeffRef(i, i) += shift;
  Eigen::SimplicialLDLT<Sparse> factor(shifted);
  if (factor.info() != Eigen::Success) throw std::runtime_error("laplacian_eigenpairs: factorisation failed");

  // Fixed start vectors: the result must not depend on any run's seed.
  Rng rng(0x51de5eedULL);
  Eigen::MatrixXd x(n, block);
  for (Eigen::Index c = 0; c < block; ++c) {
    for (Eigen::Index r = 0; r < n; ++r) x(r, c) = rng.uniform() - 0.5;
  }
  auto deflate = [&](Eigen::MatrixXd& y) { y -= p.trivial * (p.trivial.transpose() * y); };
  deflate(x);
  x = orthonormal_basis(x);

  const double tolerance = 1e-11 * p.spectral_bound;
  EigenPairs out;
  Eigen::VectorXd theta;
  for (int it = 1; it <= 500; ++it) {
    Eigen::MatrixXd y = factor.solve(x);
    deflate(y);
    Eigen::MatrixXd q = orthonormal_basis(y);
    deflate(q);  // remove what rounding let back in before the Rayleigh-Ritz step
    q = orthonormal_basis(q);
    const Eigen::MatrixXd mq = p.m * q;
    Eigen::MatrixXd h = q.transpose() * mq;
    h = 0.5 * (h + h.transpose()).eval();
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> small(h);
    theta = small.eigenvalues();
    x = q * small.eigenvectors();
    const Eigen::MatrixXd mx = mq * small.eigenvectors();
    double worst = 0.0;
    for (int i = 0; i < count; ++i) {
      worst = std::max(worst, (mx.col(i) - theta[i] * x.col(i)).norm());
    }
    out.iterations = it;
    if (worst <= tolerance) break;
  }
  out.values = theta.head(count);
  out.vectors = x.leftCols(count);
  return out;
}

}  // namespace

Eigen::VectorXd EigenPairs::generalized(int i, const Eigen::VectorXd& degrees) const {
  Eigen::VectorXd y = vectors.col(i);
  if (degrees.size() == y.size()) y = y.cwiseQuotient(degrees.cwiseSqrt());
  const double norm = y.norm();
  if (norm > 0.0) y /= norm;
  return y;
}

Eigen::VectorXd weighted_degrees(const CompactGraph& graph) {
  Eigen::VectorXd deg(graph.num_vertices());
  for (int v = 0; v < graph.num_vertices(); ++v) {
    double total = 0.0;
    for (double w : graph.neighbour_weights(v)) total += w;
    deg[v] = total;
  }
  return deg;
}

EigenPairs laplacian_eigenpairs(const CompactGraph& graph, int count, LaplacianKind kind, EigenMethod method) {
  const int n = graph.num_vertices();
  if (graph.kind != GraphKind::undirected)
    throw std::invalid_argument("laplacian_eigenpairs: graph must be undirected");
  if (count < 1 || n < count + 1) throw std::invalid_argument("laplacian_eigenpairs: need at least count + 1 vertices");
  const Problem problem = build_problem(graph, kind);
  if (method == EigenMethod::automatic) method = n <= dense_limit ? EigenMethod::dense : EigenMethod::iterative;
  // The iterative method needs a block of count + 1 vectors besides the trivial one.
  if (method == EigenMethod::iterative && n < count + 3) method = EigenMethod::dense;
  EigenPairs out;
  if (method == EigenMethod::dense) {
    out = solve_dense(problem, count);
  } else {
    // sigma small against lambda_2 keeps the convergence ratio (lambda_i + s)/(lambda_b+1 + s) low;
    // the trivial direction, amplified by 1/sigma, is projected out after every solve.
    double scale = 1.0;
    if (kind == LaplacianKind::unnormalized) {
      double total_degree = 0.0;
      for (int v = 0; v < n; ++v) total_degree += problem.m.coeff(v, v);
      scale = total_degree / n;
    }
    out = solve_iterative(problem, count, 1e-3 * scale);
  }
  normalise_signs(out.vectors);
  return out;
}

}  // namespace subgoal::baselines
