#include "subgoal/baselines/spectral.hpp"

#include <Spectra/MatOp/SparseSymShiftSolve.h>
#include <Spectra/SymEigsShiftSolver.h>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>

#include "subgoal/error.hpp"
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
void normalise_signs(Eigen::MatrixXd& vectors, double tolerance = 1e-9) {
  for (Eigen::Index c = 0; c < vectors.cols(); ++c) {
    const double largest = vectors.col(c).cwiseAbs().maxCoeff();
    Eigen::Index first = 0;
    while (std::abs(vectors(first, c)) < largest * (1.0 - tolerance)) ++first;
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

// Spectra's implicitly restarted Lanczos in shift-invert mode around -shift (sparse LU of
// L + shift I), for the count + 1 smallest eigenpairs; the first (trivial) pair is dropped.
EigenPairs solve_spectra(const Problem& p, int count, double shift) {
  const Eigen::Index n = p.m.rows();
  const Eigen::Index nev = count + 1;
  const Eigen::Index ncv = std::min<Eigen::Index>(n, std::max<Eigen::Index>(2 * nev + 1, 20));
  Spectra::SparseSymShiftSolve<double> op(p.m);
  Spectra::SymEigsShiftSolver<Spectra::SparseSymShiftSolve<double>> eigs(op, nev, ncv, -shift);
  eigs.init();  // Spectra's fixed-seed start vector: deterministic
  eigs.compute(Spectra::SortRule::LargestMagn, 1000, 1e-13, Spectra::SortRule::SmallestAlge);
  if (eigs.info() != Spectra::CompInfo::Successful)
    throw std::runtime_error("laplacian_eigenpairs: Spectra did not converge");
  Eigen::VectorXd values = eigs.eigenvalues();
  Eigen::MatrixXd vectors = eigs.eigenvectors();
  std::vector<Eigen::Index> order(static_cast<std::size_t>(values.size()));
  for (Eigen::Index i = 0; i < values.size(); ++i) order[static_cast<std::size_t>(i)] = i;
  std::stable_sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) { return values[a] < values[b]; });
  EigenPairs out;
  out.values.resize(count);
  out.vectors.resize(n, count);
  for (int i = 0; i < count; ++i) {
    out.values[i] = values[order[static_cast<std::size_t>(i) + 1]];
    out.vectors.col(i) = vectors.col(order[static_cast<std::size_t>(i) + 1]).normalized();
  }
  out.iterations = static_cast<int>(eigs.num_iterations());
  return out;
}

// Replaces each cluster of tied eigenvalues (see canonical_laplacian_eigenpairs) by a basis of its
// eigenspace that depends only on the eigenspace: pivoted Gram-Schmidt on the columns of the
// spectral projector P = V V^T, the pivot being the state with the largest remaining diagonal
// P_ii (lowest index among values within a relative eigenvector_tie_tolerance).
void canonicalise_cluster(Eigen::MatrixXd& vectors, Eigen::Index first, Eigen::Index size) {
  Eigen::MatrixXd remaining = vectors.middleCols(first, size);
  for (Eigen::Index j = 0; j < size; ++j) {
    const Eigen::VectorXd diagonal = remaining.rowwise().squaredNorm();
    const double largest = diagonal.maxCoeff();
    Eigen::Index pivot = 0;
    while (diagonal[pivot] < largest * (1.0 - eigenvector_tie_tolerance)) ++pivot;
    const Eigen::VectorXd c = remaining.row(pivot).transpose();  // V^T e_pivot
    vectors.col(first + j) = (remaining * c).normalized();       // P e_pivot / ||P e_pivot||
    if (j + 1 == size) break;
    // An orthonormal basis of the part of the span orthogonal to the chosen vector.
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(c);
    const Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(c.size(), c.size());
    remaining = (remaining * q.rightCols(c.size() - 1)).eval();
  }
}

// Refuses graphs beyond the solver's documented limit (spectral.hpp) before allocating anything.
void check_size(int n, EigenMethod method) {
  if (method == EigenMethod::dense && n > dense_vertex_limit) {
    throw Error(
        fmt::format("laplacian eigen-solve: the graph has {} vertices, more than the dense solver's limit of {} "
                    "(an n x n matrix of {:.1f} GB); use the sparse solver (EigenMethod::spectra)",
                    n, dense_vertex_limit, 8.0 * n * static_cast<double>(n) / 1e9));
  }
  if (method != EigenMethod::dense && n > sparse_vertex_limit) {
    throw Error(
        fmt::format("laplacian eigen-solve: the observed graph has {} vertices, more than the sparse solver's "
                    "limit of {} (subgoal::baselines::sparse_vertex_limit); use a smaller map or fewer "
                    "episodes for the spectral sources",
                    n, sparse_vertex_limit));
  }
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
  if (method == EigenMethod::automatic) method = n <= dense_limit ? EigenMethod::dense : EigenMethod::spectra;
  // The iterative method needs a block of count + 1 vectors besides the trivial one.
  if (method == EigenMethod::iterative && n < count + 3) method = EigenMethod::dense;
  check_size(n, method);
  const Problem problem = build_problem(graph, kind);
  EigenPairs out;
  if (method == EigenMethod::dense) {
    out = solve_dense(problem, count);
  } else if (method == EigenMethod::spectra) {
    out =
        solve_spectra(problem, count, kind == LaplacianKind::unnormalized ? 1e-3 * problem.m.diagonal().mean() : 1e-3);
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

EigenPairs canonical_laplacian_eigenpairs(const CompactGraph& graph, int count, LaplacianKind kind,
                                          EigenMethod method) {
  const int n = graph.num_vertices();
  if (count < 1 || n < count + 1) throw std::invalid_argument("laplacian_eigenpairs: need at least count + 1 vertices");
  const double bound = kind == LaplacianKind::unnormalized ? 2.0 * weighted_degrees(graph).maxCoeff() : 2.0;
  const double tie = eigenvalue_tie_tolerance * bound;
  // Solve for a few pairs beyond the wanted ones, so that a cluster the last wanted pair belongs
  // to is seen whole; widen while the cluster reaches the last pair solved for.
  int solved = std::min(n - 1, count + 2);
  EigenPairs pairs;
  for (;;) {
    pairs = laplacian_eigenpairs(graph, solved, kind, method);
    const bool cluster_cut = solved < n - 1 && pairs.values[solved - 1] - pairs.values[count - 1] <= tie;
    if (!cluster_cut) break;
    solved = std::min(n - 1, solved + 4);
  }
  Eigen::Index first = 0;
  while (first < count) {
    Eigen::Index size = 1;
    while (first + size < solved && pairs.values[first + size] - pairs.values[first + size - 1] <= tie) ++size;
    if (size > 1) canonicalise_cluster(pairs.vectors, first, size);
    first += size;
  }
  EigenPairs out;
  out.values = pairs.values.head(count);
  out.vectors = pairs.vectors.leftCols(count);
  out.iterations = pairs.iterations;
  normalise_signs(out.vectors, eigenvector_tie_tolerance);
  return out;
}

}  // namespace subgoal::baselines
