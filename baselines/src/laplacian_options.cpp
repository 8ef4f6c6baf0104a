#include "subgoal/baselines/laplacian_options.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include <fmt/format.h>

#include "subgoal/error.hpp"

namespace subgoal::baselines {

void LaplacianOptionsConfig::validate() const { check_params(*this); }

LaplacianOptionsConfig LaplacianOptionsConfig::defaults(LaplacianFamily family) {
  const bool covering = family == LaplacianFamily::covering_options;
  LaplacianOptionsConfig config;
  config.family = family;
  config.count = covering ? 2 : 4;
  config.laplacian = covering ? LaplacianKind::unnormalized : LaplacianKind::normalized;
  return config;
}

LaplacianOptionsConfig LaplacianOptionsConfig::from_params(LaplacianFamily family, const ParamMap& params) {
  return read_params(defaults(family), params,
                     family == LaplacianFamily::covering_options ? "covering-options" : "eigenoptions");
}

namespace {

// argmin and argmax of a vector; values within eigenvector_tie_tolerance * max |f| of the extreme
// are equal, the lowest index among them wins (so rounding cannot pick between mirror images).
std::pair<int, int> extremes_of(const Eigen::VectorXd& f) {
  const double slack = eigenvector_tie_tolerance * f.cwiseAbs().maxCoeff();
  const double lowest = f.minCoeff();
  const double highest = f.maxCoeff();
  int lo = 0;
  int hi = 0;
  while (f[lo] > lowest + slack) ++lo;
  while (f[hi] < highest - slack) ++hi;
  return {lo, hi};
}

// The graph with every weight set to 1 (A_uv = 1 for an observed adjacency).
CompactGraph unweighted(CompactGraph g) {
  std::fill(g.weights.begin(), g.weights.end(), 1.0);
  return g;
}

CompactGraph with_edge(const CompactGraph& g, int a, int b) {
  std::vector<WeightedEdge> edges;
  for (int u = 0; u < g.num_vertices(); ++u) {
    const auto nb = g.neighbours(u);
    const auto w = g.neighbour_weights(u);
    for (std::size_t k = 0; k < nb.size(); ++k) {
      if (u < nb[k])
        edges.push_back({g.states[static_cast<std::size_t>(u)], g.states[static_cast<std::size_t>(nb[k])], w[k]});
    }
  }
  bool present = false;
  for (int v : g.neighbours(a)) present = present || v == b;
  if (!present) edges.push_back({g.states[static_cast<std::size_t>(a)], g.states[static_cast<std::size_t>(b)], 1.0});
  return make_compact_graph(static_cast<int>(g.vertex_of.size()), g.states, edges, GraphKind::undirected);
}

}  // namespace

CoveringOptions covering_options(const CompactGraph& graph, int count, LaplacianKind kind, EigenMethod method) {
  CoveringOptions out;
  CompactGraph g = graph;
  for (int i = 0; i < count; ++i) {
    const EigenPairs fiedler = canonical_laplacian_eigenpairs(g, 1, kind, method);
    if (i == 0) out.first_fiedler = fiedler.vectors.col(0);
    const auto [lo, hi] = extremes_of(fiedler.vectors.col(0));
    out.pairs.emplace_back(lo, hi);
    if (i + 1 < count) g = with_edge(g, lo, hi);  // the option makes v_min and v_max adjacent
  }
  return out;
}

LaplacianOptionsSource::LaplacianOptionsSource(const SourceContext& context, LaplacianOptionsConfig config)
    : SubgoalSource(context, config.postprocess),
      config_(config),
      counts_(context.num_states()),
      scores_(static_cast<std::size_t>(context.num_states()), 0.0) {
  config_.validate();
  // The solve would refuse a graph beyond the solver's limit (spectral.hpp) after the episodes
  // ran: a run that could observe one is refused now, before any work.
  const bool dense = config_.method == EigenMethod::dense;
  const int limit = dense ? dense_vertex_limit : sparse_vertex_limit;
  if (context.max_observed_states > limit)
    throw ConfigError(
        config_.family == LaplacianFamily::covering_options ? "covering-options" : "eigenoptions",
        fmt::format("the run's experience can reach {} distinct states (of the map's {}), more than the {} "
                    "eigen-solver's limit of {}; use fewer episodes or steps per episode (--episodes, --max-steps), "
                    "a shorter log or a smaller map",
                    context.max_observed_states, context.num_states(), dense ? "dense" : "sparse", limit));
}

void LaplacianOptionsSource::do_begin_episode(StateId start, const QTableView&) { counts_.mark_visited(start); }

void LaplacianOptionsSource::do_observe(const Transition& t, const QTableView&) { counts_.add(t.state, t.next_state); }

void LaplacianOptionsSource::do_end_episode() {
  ++episodes_;
  if (episodes_ % static_cast<std::uint64_t>(config_.recompute_every) != 0) return;
  const std::pair<int, int> signature{counts_.num_visited(), counts_.num_arcs()};
  if (signature == computed_for_) return;  // same graph, same (deterministic) result
  computed_for_ = signature;
  std::fill(scores_.begin(), scores_.end(), 0.0);
  extremes_.clear();
  const CompactGraph all = unweighted(compact_graph(counts_, GraphKind::undirected));
  const std::vector<int> component = largest_component(all);
  const CompactGraph g = induced_subgraph(all, component);
  const int n = g.num_vertices();
  if (n < 3) return;
  auto state = [&](int v) { return g.states[static_cast<std::size_t>(v)]; };
  if (config_.family == LaplacianFamily::covering_options) {
    const CoveringOptions options = covering_options(g, config_.count, config_.laplacian, config_.method);
    const Eigen::VectorXd& f = options.first_fiedler;
    const double scale = f.cwiseAbs().maxCoeff();
    for (int v = 0; v < n; ++v) scores_[static_cast<std::size_t>(state(v))] = std::abs(f[v]) / scale;
    for (const auto& [lo, hi] : options.pairs) {
      extremes_.push_back(state(lo));
      extremes_.push_back(state(hi));
    }
  } else {
    const int k = std::min(config_.count, n - 1);
    const EigenPairs pairs = canonical_laplacian_eigenpairs(g, k, config_.laplacian, config_.method);
    for (int i = 0; i < k; ++i) {
      const Eigen::VectorXd e = pairs.vectors.col(i);
      const double scale = e.cwiseAbs().maxCoeff();
      for (int v = 0; v < n; ++v) {
        double& s = scores_[static_cast<std::size_t>(state(v))];
        s = std::max(s, std::abs(e[v]) / scale);
      }
      const auto [lo, hi] = extremes_of(e);
      extremes_.push_back(state(lo));
      extremes_.push_back(state(hi));
    }
  }
  std::sort(extremes_.begin(), extremes_.end());
  extremes_.erase(std::unique(extremes_.begin(), extremes_.end()), extremes_.end());
}

Detection LaplacianOptionsSource::do_detect() const {
  if (config_.detect == DetectRule::postprocess) return default_detection(scores());
  Detection d;
  d.subgoals = extremes_;
  return d;
}

void LaplacianOptionsSource::do_reset() {
  counts_.clear();
  episodes_ = 0;
  computed_for_ = {-1, -1};
  std::fill(scores_.begin(), scores_.end(), 0.0);
  extremes_.clear();
}

}  // namespace subgoal::baselines
