#pragma once
/// \file spectral.hpp
/// The smallest non-trivial eigenpairs of a graph Laplacian, shared by L-cut (Shi & Malik's
/// normalised cut), covering options (Jinnai et al. 2019, the Fiedler vector) and eigenoptions
/// (Machado et al. 2017).
///
/// With W the symmetric weight matrix and D = diag(W 1):
/// - `LaplacianKind::unnormalized`: L = D - W, eigenproblem L x = lambda x;
/// - `LaplacianKind::normalized`: L_sym = I - D^{-1/2} W D^{-1/2}, eigenproblem L_sym u = lambda u.
///   Shi & Malik's generalised vectors (D - W) y = lambda D y are y = D^{-1/2} u (`generalized()`).
/// The trivial eigenvector (constant, resp. D^{1/2} 1) is excluded: the first returned pair is
/// the Fiedler pair (algebraic connectivity lambda_2).

#include <Eigen/Core>

#include "subgoal/transition_graph.hpp"

namespace subgoal::baselines {

enum class LaplacianKind { unnormalized, normalized };

/// How the eigenpairs are computed.
enum class EigenMethod {
  automatic,  ///< dense for small graphs (n <= dense_limit), Spectra otherwise
  dense,      ///< Eigen::SelfAdjointEigenSolver on the dense matrix: O(n^3) time, O(n^2) memory
  iterative,  ///< shift-invert block subspace iteration with a sparse LDL^T factorisation
  spectra,    ///< Spectra's shift-invert Lanczos (SymEigsShiftSolver, sparse LU), tolerance 1e-13
};

/// Two eigenvalues tie when they differ by at most this times the spectral bound (2 max degree
/// for L, 2 for L_sym): far above what either solver's rounding leaves (about 1e-13 of the bound
/// on the benchmark rooms), far below the gaps of eigenvalues that are distinct by structure.
inline constexpr double eigenvalue_tie_tolerance = 1e-8;
/// Two eigenvector entries (or two diagonal entries of a spectral projector) tie when they differ
/// by at most this relative to the largest magnitude; above the iterative solvers' eigenvector
/// error (residual / eigen-gap, about 1e-8) on the benchmark rooms.
inline constexpr double eigenvector_tie_tolerance = 1e-6;

/// Graphs up to this many vertices are solved densely by EigenMethod::automatic. Larger ones go
/// to Spectra (Debian libspectra-dev, header-only): on every built-in room it gives the same
/// subgoals as the dense solver and the hand-written subspace iteration (tests), and `subgoal
/// compare` wrote identical l-cut, covering-options and eigenoptions results with either iterative
/// solver (see docs/sources/README.md); the subspace iteration stays as the differential reference.
inline constexpr int dense_limit = 24;

/// The largest graph EigenMethod::dense accepts: its n x n matrix takes 8 n^2 bytes (128 MiB at
/// 4096) and the solve O(n^3) time; beyond it the dense path would run out of memory (80 GB at
/// 10^5 vertices), so it refuses with an error naming this limit.
inline constexpr int dense_vertex_limit = 4096;
/// The largest graph the sparse solvers (Spectra, subspace iteration) accept. Measured on fully
/// observed open and multi-room grids (docs/sources/eigenoptions.md): 2-6 s CPU a solve at 10^5
/// vertices; at 10^6 one Fiedler solve had not finished after 190 s of CPU and held 1.85 GB
/// (Spectra's sparse LU fill grows faster than n). Larger graphs are refused with an error naming
/// this limit rather than running for many minutes or out of memory.
inline constexpr int sparse_vertex_limit = 250000;

/// The `count` smallest non-trivial eigenpairs.
struct EigenPairs {
  Eigen::VectorXd values;   ///< ascending, size count
  Eigen::MatrixXd vectors;  ///< n x count, unit 2-norm columns (of L or L_sym)
  int iterations = 0;       ///< subspace iterations used (0 for the dense method)
  /// For a normalised Laplacian, the column `i` mapped to Shi & Malik's generalised vector
  /// y = D^{-1/2} u (returned unit-normalised). For an unnormalised one, the column itself.
  Eigen::VectorXd generalized(int i, const Eigen::VectorXd& degrees) const;
};

/// The `count` smallest eigenpairs of the Laplacian of `graph` above the trivial one.
/// Preconditions: the graph is undirected, connected (use `largest_component` first), has
/// positive edge weights and at least `count + 1` vertices.
///
/// Iterative method: block inverse subspace iteration with Rayleigh-Ritz (Saad, "Numerical
/// methods for large eigenvalue problems", ch. 5) on (L + sigma I)^{-1}, sigma = 1e-3 * mean
/// degree (resp. 1e-3), block size 2 count + 4, the trivial vector projected out after every
/// solve, stopped when every wanted residual ||L x - lambda x|| is below 1e-11 times the spectral
/// radius bound 2 max degree (resp. 2), at most 500 iterations. Start vectors come from a fixed
/// generator, so results are deterministic. Cost per iteration O(nnz(LDL^T) (count + 4)); the
/// factorisation (AMD ordering) is done once.
///
/// Graphs above `dense_vertex_limit` (method dense) or `sparse_vertex_limit` (the others) throw
/// subgoal::Error naming the limit before any allocation of the solver.
///
/// Eigenvector signs are normalised so that the entry of largest magnitude is positive (the
/// lowest index among magnitudes within a relative 1e-9 of the largest). Iterative eigenvectors
/// are accurate to about residual / eigen-gap (typically 1e-8 on the benchmark rooms). For a repeated eigenvalue the
/// basis of its eigenspace is whatever the method converges to.
EigenPairs laplacian_eigenpairs(const CompactGraph& graph, int count, LaplacianKind kind,
                                EigenMethod method = EigenMethod::automatic);

/// `laplacian_eigenpairs` with ties decided the same way whatever the solver, so that the states
/// derived from the vectors do not depend on the method or on the last bit:
/// - eigenvalues within `eigenvalue_tie_tolerance` (relative to the spectral bound) form a
///   cluster (a repeated eigenvalue); its eigenspace, not the basis a solver happened to return,
///   decides: the cluster's vectors are replaced by pivoted Gram-Schmidt on the columns of the
///   spectral projector P = V V^T (pivot: the largest remaining diagonal entry, lowest index among
///   ties), a basis that depends only on the eigenspace. A cluster the `count`-th pair belongs
///   to is solved for whole (a few extra pairs are computed);
/// - signs: the entry of largest magnitude is positive, entries within
///   `eigenvector_tie_tolerance` of it count as equal (lowest index decides).
/// Cost: one solve for count + 2 pairs (more when a cluster straddles the end), plus O(n m^2) per
/// cluster of size m.
EigenPairs canonical_laplacian_eigenpairs(const CompactGraph& graph, int count, LaplacianKind kind,
                                          EigenMethod method = EigenMethod::automatic);

/// The weighted degrees D = W 1 of an undirected compact graph.
Eigen::VectorXd weighted_degrees(const CompactGraph& graph);

}  // namespace subgoal::baselines
