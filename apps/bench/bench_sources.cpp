// Per-step `observe` cost and per-episode `end_episode` cost of every registered source (the
// core's free-energy and all baselines) on four-rooms and on open 50 x 50 and 200 x 200 grids.
//
// Experience is recorded once per map from the library's episode loop (run_episode, SARSA with
// the default schedule, slip 0.33, seed 1, 10 episodes of at most 500 steps) and replayed into
// each source with a learner view that holds the recorded Q(s, a) after each update (all the
// free-energy source reads), so every source is timed on identical transitions.
//
//   observe/<map>/<source>:     one recorded episode per iteration (begin_episode + observe of
//                               every step, end_episode never called, so the per-episode work
//                               stays out); counters: `steps` = observe calls per iteration and
//                               `per_step` = CPU time per observe call.
//   end_episode/<map>/<source>: each iteration resets the source and replays all recorded episodes
//                               untimed, then times the last end_episode alone (graph
//                               rebuilds, eigen-solves, max-flow, Otsu + NMS). A fixed number of
//                               iterations (100; 20 on the 200 x 200 grid) keeps the untimed
//                               replay from dominating the run time.
//
// Graph baselines at scale, on fully observed graphs (every move of the map observed once: the
// worst case a source can meet on that map) of open grids and of multi-room grids with 10^4,
// 10^5 and 10^6 states (`regular_rooms_text` of subgoal/large_maps.hpp):
//   betweenness/<map>/exact | pivots:K:  exact Brandes (Boost.Graph) or the Brandes-Pich estimate
//                               from K pivots on the compact graph (graph built untimed);
//   betweenness_source/<map>/pivots:K:   a BetweennessSource's end_episode after the whole map was
//                               observed: graph build + estimate + scores (Otsu + NMS stay out);
//   spectral/<map>/<problem>:   the eigen-solves of l-cut (Fiedler vector of L_sym), eigenoptions
//                               (4 canonical vectors of L_sym) and covering options (2 options, L),
//                               on the maps within baselines::sparse_vertex_limit.
#include <benchmark/benchmark.h>

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "subgoal/baselines/betweenness.hpp"
#include "subgoal/baselines/laplacian_options.hpp"
#include "subgoal/baselines/register.hpp"
#include "subgoal/baselines/spectral.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/episode.hpp"
#include "subgoal/grid_world.hpp"
#include "subgoal/large_maps.hpp"
#include "subgoal/sarsa.hpp"
#include "subgoal/source.hpp"
#include "subgoal/transition_graph.hpp"

namespace {

using namespace subgoal;

struct Step {
  Transition transition;
  double q_after = 0.0;
  double epsilon = 0.0;
};
struct Episode {
  StateId start = 0;
  std::vector<Step> steps;
};

struct Recorder {
  std::vector<Episode>* out;
  template <class L>
  void on_episode_begin(StateId s, const L&) {
    out->push_back({s, {}});
  }
  template <class L>
  void on_step(const Transition& t, const L& learner) {
    out->back().steps.push_back({t, learner.q(t.state, t.action), learner.epsilon()});
  }
  template <class S, class L>
  void on_episode_end(const S&, const L&) {}
};

std::string open_grid_text(int rows, int cols) { return open_room_text(rows, cols); }

// A large map and its fully observed graph, built on first use (a filtered run builds only the
// maps it times, so its peak memory is that map's).
struct LargeMap {
  std::string name;
  std::function<std::string()> text;
  int expected_states = 0;  // decides registration without building the map
  std::shared_ptr<const GridMap> map;
  CompactGraph graph;  // all moves, undirected
  void build() {
    if (map) return;
    map = std::make_shared<const GridMap>(GridMap::parse(text(), "<" + name + ">"));
    graph = compact_graph(adjacent_moves(*map), GraphKind::undirected);
  }
};

void graph_counters(benchmark::State& state, const CompactGraph& g) {
  state.counters["vertices"] = g.num_vertices();
  state.counters["arcs"] = g.num_arcs();
}

void bench_betweenness(benchmark::State& state, LargeMap* m, int pivots) {
  m->build();
  std::vector<int> chosen;
  if (pivots > 0) {
    Rng rng(7);
    chosen = baselines::draw_pivots(m->graph.num_vertices(), pivots, rng);
  }
  for (auto _ : state) {
    auto values = pivots > 0 ? baselines::pivot_betweenness(m->graph, chosen) : baselines::exact_betweenness(m->graph);
    benchmark::DoNotOptimize(values.data());
  }
  graph_counters(state, m->graph);
}

void bench_betweenness_source(benchmark::State& state, LargeMap* m, int pivots) {
  m->build();
  baselines::BetweennessConfig config;
  config.pivots = pivots;
  baselines::BetweennessSource source(SourceContext{m->map, m->map->num_actions(), 1}, config);
  const int n = m->map->num_states();
  std::vector<double> table(static_cast<std::size_t>(n * m->map->num_actions()), 0.0);
  const QTableView view{table.data(), n, m->map->num_actions(), 0.1};
  const int dr[4] = {-1, 1, 0, 0};
  const int dc[4] = {0, 0, -1, 1};
  for (auto _ : state) {
    state.PauseTiming();
    source.reset();
    source.begin_episode(m->map->start(), view);
    for (StateId s = 0; s < n; ++s) {
      const Cell c = m->map->cell(s);
      for (int a = 0; a < 4; ++a) {
        if (auto t = m->map->state_at({c.row + dr[a], c.col + dc[a]}))
          source.observe({s, a, -1.0, *t, false, false}, view);
      }
    }
    state.ResumeTiming();
    source.end_episode();
  }
  graph_counters(state, m->graph);
}

enum class SpectralProblem { l_cut, eigenoptions, covering_options };

void bench_spectral(benchmark::State& state, LargeMap* m, SpectralProblem problem) {
  m->build();
  for (auto _ : state) {
    if (problem == SpectralProblem::l_cut) {
      auto pairs = baselines::laplacian_eigenpairs(m->graph, 1, baselines::LaplacianKind::normalized);
      benchmark::DoNotOptimize(pairs.values.data());
    } else if (problem == SpectralProblem::eigenoptions) {
      auto pairs = baselines::canonical_laplacian_eigenpairs(m->graph, 4, baselines::LaplacianKind::normalized);
      benchmark::DoNotOptimize(pairs.values.data());
    } else {
      auto options = baselines::covering_options(m->graph, 2, baselines::LaplacianKind::unnormalized);
      benchmark::DoNotOptimize(options.pairs.data());
    }
  }
  graph_counters(state, m->graph);
}

struct Workload {
  std::string name;
  std::shared_ptr<const GridMap> map;
  std::vector<Episode> episodes;
  std::size_t steps = 0;
  int visited = 0;  // distinct states in the recorded experience (the observed graph's size)
};

Workload make_workload(std::string name, GridMap grid) {
  Workload w;
  w.name = std::move(name);
  w.map = std::make_shared<const GridMap>(std::move(grid));
  const GridWorld env(w.map);
  Sarsa learner(env.num_states(), env.num_actions());
  Rng rng(1);
  Recorder recorder{&w.episodes};
  for (int e = 0; e < 10; ++e) run_episode(env, learner, rng, 500, recorder);
  std::vector<unsigned char> seen(static_cast<std::size_t>(w.map->num_states()), 0);
  for (const auto& e : w.episodes) {
    w.steps += e.steps.size();
    seen[static_cast<std::size_t>(e.start)] = 1;
    for (const auto& s : e.steps) seen[static_cast<std::size_t>(s.transition.next_state)] = 1;
  }
  for (unsigned char f : seen) w.visited += f;
  return w;
}

// Replays one episode into a source; `table` is the learner view's backing store.
void replay(SubgoalSource& source, const Episode& episode, std::vector<double>& table, bool end) {
  const int n = source.num_states();
  const int actions = source.context().num_actions;
  QTableView view{table.data(), n, actions, episode.steps.empty() ? 0.3 : episode.steps.front().epsilon};
  source.begin_episode(episode.start, view);
  for (const Step& step : episode.steps) {
    table[static_cast<std::size_t>(step.transition.state * actions + step.transition.action)] = step.q_after;
    view.epsilon = step.epsilon;
    source.observe(step.transition, view);
  }
  if (end) source.end_episode();
}

void bench_observe(benchmark::State& state, const Workload* w, const SourceRegistry* registry,
                   std::string source_name) {
  auto source = registry->create(source_name, SourceContext{w->map, w->map->num_actions(), 1});
  std::vector<double> table(static_cast<std::size_t>(w->map->num_states() * w->map->num_actions()), 0.0);
  std::size_t e = 0;
  std::size_t steps = 0;
  for (auto _ : state) {
    const Episode& episode = w->episodes[e];
    replay(*source, episode, table, false);
    steps += episode.steps.size();
    e = (e + 1) % w->episodes.size();
  }
  state.counters["steps"] = benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kAvgIterations);
  // A rate counter is divided by the measured CPU time; inverted, it is seconds per observe call.
  state.counters["per_step"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["states"] = w->map->num_states();
  state.counters["visited"] = w->visited;
}

void bench_end_episode(benchmark::State& state, const Workload* w, const SourceRegistry* registry,
                       std::string source_name) {
  auto source = registry->create(source_name, SourceContext{w->map, w->map->num_actions(), 1});
  std::vector<double> table(static_cast<std::size_t>(w->map->num_states() * w->map->num_actions()), 0.0);
  for (auto _ : state) {
    // Untimed: the source sees all recorded episodes from a reset, so the timed end_episode does
    // the full per-episode work (sources that cache results for an unchanged graph cannot skip it).
    state.PauseTiming();
    source->reset();
    for (std::size_t e = 0; e + 1 < w->episodes.size(); ++e) replay(*source, w->episodes[e], table, false);
    replay(*source, w->episodes.back(), table, false);
    state.ResumeTiming();
    source->end_episode();
  }
  state.counters["states"] = w->map->num_states();
  state.counters["visited"] = w->visited;
}

}  // namespace

int main(int argc, char** argv) {
  const SourceRegistry& registry = baselines::all_sources();
  static std::vector<Workload> workloads;
  workloads.push_back(make_workload("four-rooms", load_benchmark_room("four-rooms")));
  workloads.push_back(make_workload("open-50x50", GridMap::parse(open_grid_text(50, 50), "<open 50x50>")));
  workloads.push_back(make_workload("open-200x200", GridMap::parse(open_grid_text(200, 200), "<open 200x200>")));
  for (const auto& w : workloads) {
    for (const auto& entry : registry.entries()) {
      benchmark::RegisterBenchmark(("observe/" + w.name + "/" + entry.name).c_str(), bench_observe, &w, &registry,
                                   entry.name)
          ->Unit(benchmark::kMicrosecond);
      benchmark::RegisterBenchmark(("end_episode/" + w.name + "/" + entry.name).c_str(), bench_end_episode, &w,
                                   &registry, entry.name)
          ->Unit(benchmark::kMicrosecond)
          ->Iterations(w.map->num_states() > 10000 ? 20 : 100);
    }
  }
  // Large fully observed maps: open and multi-room, 10^4 .. 10^6 states.
  static std::vector<LargeMap> large;
  for (int side : {100, 316, 1000}) {
    const std::string size = std::to_string(side) + "x" + std::to_string(side);
    large.push_back({"open-" + size, [side] { return open_grid_text(side, side); }, side * side, nullptr, {}});
  }
  // 10 x 10 rooms of side 9, 31, 99: 8.3k, 96k and 980k states.
  for (int side : {9, 31, 99}) {
    large.push_back({"rooms-10x10x" + std::to_string(side),
                     [side] { return regular_rooms_text(10, 10, side); },
                     100 * side * side + 180,
                     nullptr,
                     {}});
  }
  for (auto& m : large) {
    const int n = m.expected_states;
    if (n <= 20000) {
      benchmark::RegisterBenchmark(("betweenness/" + m.name + "/exact").c_str(), bench_betweenness, &m, 0)
          ->Unit(benchmark::kMillisecond)
          ->Iterations(1);
    }
    for (int k : {16, 64, 256}) {
      benchmark::RegisterBenchmark(("betweenness/" + m.name + "/pivots:" + std::to_string(k)).c_str(),
                                   bench_betweenness, &m, k)
          ->Unit(benchmark::kMillisecond)
          ->Iterations(n > 200000 ? 1 : 3);
    }
    benchmark::RegisterBenchmark(("betweenness_source/" + m.name + "/pivots:64").c_str(), bench_betweenness_source, &m,
                                 64)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(n > 200000 ? 1 : 3);
    {
      const std::pair<const char*, SpectralProblem> problems[] = {
          {"l-cut", SpectralProblem::l_cut},
          {"eigenoptions", SpectralProblem::eigenoptions},
          {"covering-options", SpectralProblem::covering_options}};
      for (const auto& p : problems) {
        // Up to the sparse solvers' limit (10^6 states: an error naming it).
        if (n > baselines::sparse_vertex_limit) continue;
        benchmark::RegisterBenchmark(("spectral/" + m.name + "/" + p.first).c_str(), bench_spectral, &m, p.second)
            ->Unit(benchmark::kMillisecond)
            ->Iterations(1);
      }
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
