#include "subgoal/baselines/betweenness.hpp"

#include <algorithm>
#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/betweenness_centrality.hpp>
#include <boost/property_map/property_map.hpp>
#include <cmath>
#include <numeric>

#include <fmt/format.h>

#include "subgoal/error.hpp"
#include "subgoal/random.hpp"

namespace subgoal::baselines {

void BetweennessConfig::validate() const { check_params(*this); }

BetweennessConfig BetweennessConfig::from_params(const ParamMap& params) {
  return read_params(BetweennessConfig{}, params, "betweenness");
}

namespace {

// Both normalisations reduce to 1 / ((n-1)(n-2)) on the full-source sum of dependencies: the
// undirected sum counts every unordered pair twice (Boost halves it), and the undirected
// normaliser (n-1)(n-2)/2 is half the directed one.
double normaliser(int n) { return n < 3 ? 0.0 : 1.0 / (static_cast<double>(n - 1) * static_cast<double>(n - 2)); }

template <class Graph, class Count>
std::vector<double> boost_betweenness(const CompactGraph& g) {
  const int n = g.num_vertices();
  Graph bg(static_cast<std::size_t>(n));
  for (int u = 0; u < n; ++u) {
    for (int v : g.neighbours(u)) {
      // An undirected CompactGraph stores each edge twice; Boost gets it once.
      if (g.kind == GraphKind::directed || u < v) {
        boost::add_edge(static_cast<std::size_t>(u), static_cast<std::size_t>(v), bg);
      }
    }
  }
  const auto index = boost::get(boost::vertex_index, bg);
  std::vector<double> centrality(static_cast<std::size_t>(n), 0.0);
  std::vector<std::vector<typename boost::graph_traits<Graph>::edge_descriptor>> incoming(static_cast<std::size_t>(n));
  std::vector<double> distance(static_cast<std::size_t>(n), 0.0);
  std::vector<Count> dependency(static_cast<std::size_t>(n), 0);
  // The short overload counts shortest paths (sigma) in degree_size_type, an integer that
  // overflows on open grids from 35 x 35 cells (sigma between corners = C(68, 34) > 2^64).
  // A double sigma keeps the ratios sigma_sv / sigma_sw correct to rounding.
  std::vector<Count> path_count(static_cast<std::size_t>(n), 0);
  boost::brandes_betweenness_centrality(bg, boost::make_iterator_property_map(centrality.begin(), index),
                                        boost::dummy_property_map(),
                                        boost::make_iterator_property_map(incoming.begin(), index),
                                        boost::make_iterator_property_map(distance.begin(), index),
                                        boost::make_iterator_property_map(dependency.begin(), index),
                                        boost::make_iterator_property_map(path_count.begin(), index), index);
  // Boost's result is the raw sum, halved for undirected graphs; normalise to [0, 1].
  const double factor = g.kind == GraphKind::directed ? normaliser(n) : 2.0 * normaliser(n);
  for (double& c : centrality) c *= factor;
  return centrality;
}

bool all_finite(const std::vector<double>& values) {
  return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
}

// Thrown when even long double path counts overflow (open grids beyond about 8000 x 8000 cells).
[[noreturn]] void throw_path_count_overflow(int n) {
  throw Error(
      fmt::format("betweenness: shortest-path counts on the observed graph ({} vertices) exceed the range of "
                  "long double (about 1e4932); no estimate is possible",
                  n));
}

}  // namespace

std::vector<double> exact_betweenness(const CompactGraph& graph) {
  if (graph.num_vertices() < 3) return std::vector<double>(static_cast<std::size_t>(graph.num_vertices()), 0.0);
  using Directed = boost::adjacency_list<boost::vecS, boost::vecS, boost::directedS>;
  using Undirected = boost::adjacency_list<boost::vecS, boost::vecS, boost::undirectedS>;
  const bool directed = graph.kind == GraphKind::directed;
  std::vector<double> values =
      directed ? boost_betweenness<Directed, double>(graph) : boost_betweenness<Undirected, double>(graph);
  if (all_finite(values)) return values;
  // A double path count overflows (inf / inf = NaN) once some pair has more than ~1.8e308 shortest
  // paths: open grids beyond about 510 x 510 cells. Redo the graph with long double counts
  // (x86-64: range 1e4932); the graphs that fit in a double keep their bits.
  values =
      directed ? boost_betweenness<Directed, long double>(graph) : boost_betweenness<Undirected, long double>(graph);
  if (!all_finite(values)) throw_path_count_overflow(graph.num_vertices());
  return values;
}

namespace {

// Brandes's single-source stage from `s`: BFS counting shortest paths (sigma, in `Count`), then
// the dependency accumulation, added to `centrality` (unscaled). Returns false, leaving
// `centrality` untouched, when a path count overflowed `Count`.
template <class Count>
bool add_single_source(const CompactGraph& graph, int s, std::vector<int>& dist, std::vector<Count>& sigma,
                       std::vector<double>& delta, std::vector<int>& order, std::vector<double>& centrality) {
  std::fill(dist.begin(), dist.end(), -1);
  std::fill(sigma.begin(), sigma.end(), Count{0});
  order.clear();
  dist[static_cast<std::size_t>(s)] = 0;
  sigma[static_cast<std::size_t>(s)] = 1;
  order.push_back(s);
  for (std::size_t head = 0; head < order.size(); ++head) {  // BFS, counting shortest paths
    const int v = order[head];
    for (int w : graph.neighbours(v)) {
      if (dist[static_cast<std::size_t>(w)] < 0) {
        dist[static_cast<std::size_t>(w)] = dist[static_cast<std::size_t>(v)] + 1;
        order.push_back(w);
      }
      if (dist[static_cast<std::size_t>(w)] == dist[static_cast<std::size_t>(v)] + 1) {
        sigma[static_cast<std::size_t>(w)] += sigma[static_cast<std::size_t>(v)];
      }
    }
  }
  // Counts only grow along the BFS order's levels; an overflow shows as inf somewhere.
  for (int v : order) {
    if (!std::isfinite(sigma[static_cast<std::size_t>(v)])) return false;
  }
  // Dependency accumulation (Brandes 2001, Theorem 6):
  // delta_s(v) = sum_{w : v in P_s(w)} sigma_sv / sigma_sw * (1 + delta_s(w)).
  // Walking the successors w of v (one hop farther) finds exactly the pairs v in P_s(w), on
  // directed and undirected graphs alike, without storing predecessor lists.
  for (std::size_t i = order.size(); i-- > 0;) {
    const int v = order[i];
    double acc = 0.0;
    for (int w : graph.neighbours(v)) {
      if (dist[static_cast<std::size_t>(w)] == dist[static_cast<std::size_t>(v)] + 1) {
        acc += static_cast<double>(sigma[static_cast<std::size_t>(v)] / sigma[static_cast<std::size_t>(w)]) *
               (1.0 + delta[static_cast<std::size_t>(w)]);
      }
    }
    delta[static_cast<std::size_t>(v)] = acc;
  }
  for (int v : order) {
    if (v != s) centrality[static_cast<std::size_t>(v)] += delta[static_cast<std::size_t>(v)];
  }
  return true;
}

}  // namespace

std::vector<double> pivot_betweenness(const CompactGraph& graph, std::span<const int> pivots) {
  const int n = graph.num_vertices();
  std::vector<double> centrality(static_cast<std::size_t>(n), 0.0);
  if (n < 3 || pivots.empty()) return centrality;
  std::vector<int> dist(static_cast<std::size_t>(n));
  std::vector<double> sigma(static_cast<std::size_t>(n));
  std::vector<long double> wide_sigma;  // allocated on the first overflow only
  std::vector<double> delta(static_cast<std::size_t>(n));
  std::vector<int> order;  // vertices in non-decreasing distance (Brandes's stack S)
  order.reserve(static_cast<std::size_t>(n));
  for (int s : pivots) {
    if (add_single_source(graph, s, dist, sigma, delta, order, centrality)) continue;
    // More than ~1.8e308 shortest paths from s to some vertex (open grids beyond about 510 x 510
    // cells): this pivot again with long double counts; pivots that fit keep their bits.
    wide_sigma.resize(static_cast<std::size_t>(n));
    if (!add_single_source(graph, s, dist, wide_sigma, delta, order, centrality)) throw_path_count_overflow(n);
  }
  const double factor = static_cast<double>(n) / static_cast<double>(pivots.size()) * normaliser(n);
  for (double& c : centrality) c *= factor;
  return centrality;
}

std::vector<int> draw_pivots(int n, int k, Rng& rng) {
  std::vector<int> pool(static_cast<std::size_t>(n));
  std::iota(pool.begin(), pool.end(), 0);
  k = std::clamp(k, 0, n);
  for (int i = 0; i < k; ++i) {
    const int j = i + rng.below(n - i);
    std::swap(pool[static_cast<std::size_t>(i)], pool[static_cast<std::size_t>(j)]);
  }
  pool.resize(static_cast<std::size_t>(k));
  std::sort(pool.begin(), pool.end());
  return pool;
}

BetweennessSource::BetweennessSource(const SourceContext& context, BetweennessConfig config)
    : SubgoalSource(context, config.postprocess),
      config_(config),
      counts_(context.num_states()),
      scores_(static_cast<std::size_t>(context.num_states()), 0.0) {
  config_.validate();
}

void BetweennessSource::do_begin_episode(StateId start, const QTableView&) { counts_.mark_visited(start); }

void BetweennessSource::do_observe(const Transition& t, const QTableView&) { counts_.add(t.state, t.next_state); }

void BetweennessSource::do_end_episode() {
  const std::uint64_t episode = episodes_++;
  // Episodes are counted from 1 here: recompute at the end of episodes k, 2k, ...
  if ((episode + 1) % static_cast<std::uint64_t>(config_.recompute_every) != 0) return;
  const CompactGraph graph = compact_graph(counts_, config_.directed ? GraphKind::directed : GraphKind::undirected);
  const int n = graph.num_vertices();
  std::vector<double> values;
  if (config_.pivots == 0 || config_.pivots >= n) {
    const std::pair<int, int> signature{counts_.num_visited(), counts_.num_arcs()};
    if (signature == computed_for_) return;
    computed_for_ = signature;
    values = exact_betweenness(graph);
  } else {
    Rng rng(derive_seed(context().seed, episode));
    const std::vector<int> pivots = draw_pivots(n, config_.pivots, rng);
    values = pivot_betweenness(graph, pivots);
  }
  std::fill(scores_.begin(), scores_.end(), 0.0);
  for (int v = 0; v < n; ++v)
    scores_[static_cast<std::size_t>(graph.states[static_cast<std::size_t>(v)])] = values[static_cast<std::size_t>(v)];
}

void BetweennessSource::do_reset() {
  counts_.clear();
  std::fill(scores_.begin(), scores_.end(), 0.0);
  episodes_ = 0;
  computed_for_ = {-1, -1};
}

}  // namespace subgoal::baselines
