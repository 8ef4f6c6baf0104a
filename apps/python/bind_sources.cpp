// Subgoal sources fed from Python: step by step or from numpy arrays of logged transitions.
// All replay logic is the library's ExperienceReplay (subgoal/logged_experience.hpp).
#include <chrono>

#include <fmt/format.h>

#include "bind_common.hpp"
#include "subgoal/free_energy.hpp"
#include "subgoal/free_energy_fast.hpp"
#include "subgoal/io.hpp"
#include "subgoal/logged_experience.hpp"
#include "subgoal/state_graph.hpp"

namespace subgoal::python {
namespace {

/// The numpy columns of a log, kept alive while the C++ spans point into them.
struct Columns {
  py::array_t<std::int64_t, py::array::c_style> episode, state, action, next_state, next_action;
  py::array_t<double, py::array::c_style> reward;
  py::array_t<std::uint8_t, py::array::c_style> terminated, truncated;
  bool has_next_action = false;

  Columns(const py::handle& ep, const py::handle& s, const py::handle& a, const py::handle& r, const py::handle& s2,
          const py::handle& term, const py::handle& trunc, const py::handle& next)
      : episode(int_column(ep, "episode")),
        state(int_column(s, "state")),
        action(int_column(a, "action")),
        next_state(int_column(s2, "next_state")),
        reward(real_column(r, "reward")),
        terminated(flag_column(term, "terminated")),
        truncated(flag_column(trunc, "truncated")) {
    if (!next.is_none()) {
      next_action = int_column(next, "next_action");
      has_next_action = true;
    }
  }
  template <class T>
  static std::span<const T> span(const py::array_t<T, py::array::c_style>& a) {
    return {a.data(), static_cast<std::size_t>(a.size())};
  }
  ExperienceColumns view() const {
    ExperienceColumns c{span(episode),    span(state),      span(action),    span(reward),
                        span(next_state), span(terminated), span(truncated), {}};
    if (has_next_action) c.next_action = span(next_action);
    return c;
  }
};

py::dict experience_dict(const LoggedExperience& log) {
  py::dict d;
  d["episode"] = to_numpy(log.episode);
  d["state"] = to_numpy(log.state);
  d["action"] = to_numpy(log.action);
  d["reward"] = to_numpy(log.reward);
  d["next_state"] = to_numpy(log.next_state);
  d["terminated"] = to_numpy(log.terminated).attr("astype")("bool");
  d["truncated"] = to_numpy(log.truncated).attr("astype")("bool");
  if (!log.next_action.empty()) d["next_action"] = to_numpy(log.next_action);
  return d;
}

/// A positive integer argument (TypeError for a non-integer, ValueError outside [1, limit]).
long long checked_count(const py::object& value, const char* what, long long limit) {
  long long n = 0;
  try {
    if (py::isinstance<py::bool_>(value)) throw py::type_error();
    n = py::module_::import("operator").attr("index")(value).cast<long long>();
  } catch (const py::error_already_set&) {
    throw py::type_error(fmt::format("{}: expected an integer, got {}", what, py::repr(value).cast<std::string>()));
  } catch (const py::type_error&) {
    throw py::type_error(fmt::format("{}: expected an integer, got {}", what, py::repr(value).cast<std::string>()));
  }
  if (n < 1 || n > limit) throw py::value_error(fmt::format("{}: {} is outside [1, {}]", what, n, limit));
  return n;
}

/// The edge list of a state-graph env: an integer array of shape (E, 2) of state ids (TypeError
/// for another dtype, ValueError for another shape; ids are checked by make_state_graph).
std::vector<StateEdge> edge_list(const py::object& value, long long num_states) {
  py::array a;
  if (py::isinstance<py::array>(value)) {
    a = py::reinterpret_borrow<py::array>(value);
  } else {
    try {
      a = py::array(py::module_::import("numpy").attr("asarray")(value));
    } catch (const py::error_already_set&) {
      throw py::type_error("edges: expected an integer numpy array of shape (E, 2)");
    }
  }
  const char kind = a.dtype().kind();
  if (kind != 'i' && kind != 'u' && a.size() != 0)
    throw py::type_error(fmt::format("edges: expected an integer array of shape (E, 2), got dtype {}",
                                     py::str(a.dtype()).cast<std::string>()));
  if (a.ndim() != 2 || a.shape(1) != 2)
    throw py::value_error(
        fmt::format("edges: expected shape (E, 2), got {}", py::str(a.attr("shape")).cast<std::string>()));
  const auto ids = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(a);
  std::vector<StateEdge> edges(static_cast<std::size_t>(a.shape(0)));
  for (std::size_t k = 0; k < edges.size(); ++k) {
    const std::int64_t u = ids.data()[2 * k], v = ids.data()[2 * k + 1];
    for (std::int64_t id : {u, v})
      if (id < 0 || id >= num_states)
        throw py::value_error(
            fmt::format("edges: row {} is ({}, {}): state ids must lie in [0, {})", k, u, v, num_states));
    edges[k] = {static_cast<StateId>(u), static_cast<StateId>(v)};
  }
  return edges;
}

/// One registered source with its own replay (the learner view it needs).
///
/// Threads: every method runs under the GIL except the work of `observe_batch`, which releases it.
/// A call while that work runs in another thread would race with it (a `reset` freed what the
/// batch was writing: a crash), so every method first checks the `busy_` flag and raises
/// RuntimeError instead. Flag, check and set all happen under the GIL, so no call slips between.
class PySource {
 public:
  PySource(const std::string& name, const py::object& map, const py::object& params, long long seed,
           const std::string& q, SarsaConfig sarsa, const py::object& num_states, const py::object& num_actions,
           const py::object& edges)
      : name_(name) {
    if (seed < 0) throw py::value_error("seed: must be >= 0");
    QSource mode;
    if (q == "sarsa")
      mode = QSource::replayed_sarsa;
    else if (q == "caller")
      mode = QSource::caller;
    else
      throw ConfigError("q", fmt::format("'{}' is not 'sarsa' (replay SARSA on the stream) or 'caller'", q));
    const bool graph_env = !num_states.is_none() || !num_actions.is_none() || !edges.is_none();
    SourceContext context;
    if (graph_env) {
      // An env without a grid: its number of states and actions and a neighbourhood graph.
      if (!map.is_none()) throw py::value_error("map: give either a map or num_states/num_actions/edges, not both");
      if (num_states.is_none() || num_actions.is_none() || edges.is_none())
        throw py::value_error("a state-graph env needs all of num_states=, num_actions= and edges=");
      const long long n = checked_count(num_states, "num_states", 1LL << 30);
      const long long a = checked_count(num_actions, "num_actions", 1 << 16);
      graph_ = std::make_shared<const CompactGraph>(make_state_graph(static_cast<int>(n), edge_list(edges, n)));
      context = graph_context(graph_, static_cast<int>(a), static_cast<std::uint64_t>(seed));
    } else {
      if (map.is_none())
        throw py::type_error("map: give a map (GridMap, name, text or env) or num_states/num_actions/edges");
      map_ = to_map(map);
      // A heading map's sources see its (cell, heading) states through the state-graph path.
      context = source_context(make_world(map_), static_cast<std::uint64_t>(seed));
      graph_ = context.graph;
    }
    num_states_ = context.num_states();
    num_actions_ = context.num_actions;
    source_ = registry().create(name, context, to_params(params));
    replay_ = std::make_unique<ExperienceReplay>(num_states_, num_actions_, std::vector<SubgoalSource*>{source_.get()},
                                                 mode, sarsa);
  }

  /// The caller's view in caller mode (epsilon: given, else the schedule's for this episode).
  std::optional<QTableView> view(const py::object& q, const py::object& epsilon, const char* where) {
    if (replay_->q_source() != QSource::caller) {
      if (!q.is_none())
        throw ConfigError(
            "q", fmt::format("{}: this source replays SARSA (q='sarsa'); create it with q='caller' to pass Q", where));
      return std::nullopt;
    }
    if (q.is_none())
      throw ConfigError("q", fmt::format("{}: this source takes the caller's Q (q='caller'): pass q=", where));
    q_ = real_table(q, "q", num_states_, num_actions_);
    double eps = replay_->learner().config().schedule.epsilon(replay_->learner().episode());
    if (!epsilon.is_none()) eps = epsilon.cast<double>();
    require_in_range("epsilon", eps, 0.0, 1.0);
    return QTableView{q_.data(), num_states_, num_actions_, eps};
  }

  void begin_episode(long long start, const py::object& q, const py::object& epsilon) {
    not_busy("begin_episode");
    const StateId s = checked_state(start, num_states_, "start state");
    const auto v = view(q, epsilon, "begin_episode");
    replay_->begin_episode(s, v ? &*v : nullptr);
  }

  void observe(long long s, long long a, double r, long long s2, bool terminated, bool truncated,
               const py::object& next_action, const py::object& q, const py::object& epsilon) {
    not_busy("observe");
    const Transition t{checked_state(s, num_states_, "state"),
                       checked_action(a, num_actions_, "action"),
                       r,
                       checked_state(s2, num_states_, "next_state"),
                       terminated,
                       truncated};
    std::optional<ActionId> next;
    if (!next_action.is_none()) {
      const long long na = next_action.cast<long long>();
      if (na != -1) next = checked_action(na, num_actions_, "next_action");
    }
    const auto v = view(q, epsilon, "observe");
    replay_->observe(t, next, v ? &*v : nullptr);
  }

  void end_episode() {
    not_busy("end_episode");
    replay_->end_episode();
  }

  void observe_batch(const Columns& columns, const py::object& q, const py::object& epsilon) {
    not_busy("observe_batch");
    py::array_t<double, py::array::c_style> table;
    std::span<const double> fixed;
    if (!q.is_none()) {
      table = real_table(q, "q", num_states_, num_actions_);
      fixed = {table.data(), static_cast<std::size_t>(table.size())};
    }
    std::optional<double> eps;
    if (!epsilon.is_none()) eps = epsilon.cast<double>();
    const ExperienceColumns view = columns.view();
    // Set under the GIL; cleared after the GIL is back (the guard outlives the release).
    busy_ = true;
    const struct Clear {
      bool& flag;
      ~Clear() { flag = false; }
    } clear{busy_};
    py::gil_scoped_release release;  // the arrays stay alive in `columns` and `table`
    replay_->replay(view, fixed, eps);
  }

  py::array_t<double> scores() const {
    not_busy("scores");
    const auto s = source_->scores();
    return to_numpy(std::vector<double>(s.begin(), s.end()));
  }
  py::array_t<StateId> subgoals() const {
    not_busy("subgoals");
    return to_numpy(source_->subgoals());
  }
  /// The kernel a free-energy source evaluates with ("exact" or "fast"), None for other sources.
  py::object kernel() const {
    not_busy("kernel");
    const auto* fe = dynamic_cast<const FreeEnergySource*>(source_.get());
    if (fe == nullptr) return py::none();
    return py::str(fe->kernel() == FreeEnergyKernel::fast ? "fast" : "exact");
  }
  py::object threshold() const {
    not_busy("threshold");
    const auto t = source_->threshold();
    return t ? py::object(py::float_(*t)) : py::object(py::none());
  }
  py::list history() const {
    not_busy("history");
    py::list out;
    for (const SourceEpisode& e : replay_->history().front()) out.append(to_numpy(e.subgoals));
    return out;
  }
  py::dict diagnostics() const {
    not_busy("diagnostics");
    py::dict out;
    for (const NamedMap& d : source_->diagnostics()) out[py::str(d.name)] = to_numpy(d.values);
    return out;
  }
  py::array_t<double> q_table() const {
    not_busy("q_table");
    const QTableView v = replay_->learner().view();
    py::array_t<double> out({static_cast<py::ssize_t>(v.num_states), static_cast<py::ssize_t>(v.num_actions)});
    std::copy(v.values, v.values + v.num_states * v.num_actions, out.mutable_data());
    return out;
  }
  void reset() {
    not_busy("reset");
    replay_->reset();
  }

  const std::string& name() const { return name_; }
  int num_states() const { return num_states_; }
  int num_actions() const { return num_actions_; }
  py::object grid_map() const { return map_ ? py::cast(*map_) : py::object(py::none()); }
  py::object edges() const {
    if (!graph_) return py::none();
    return edge_array(*graph_);
  }
  const ExperienceReplay& replay() const {
    not_busy("this call");
    return *replay_;
  }

 private:
  std::string name_;
  std::shared_ptr<const GridMap> map_;         // null for a state-graph env given by its edges
  std::shared_ptr<const CompactGraph> graph_;  // the state graph, for a state-graph env or heading rooms
  int num_states_ = 0;
  int num_actions_ = 0;
  std::unique_ptr<SubgoalSource> source_;
  std::unique_ptr<ExperienceReplay> replay_;
  py::array_t<double, py::array::c_style> q_;  // the caller's table of the last step (kept alive)
  bool busy_ = false;                          // observe_batch is working without the GIL (read under it)

  void not_busy(const char* call) const {
    if (busy_)
      throw std::runtime_error(fmt::format(
          "Source.{}: this source is busy in observe_batch on another thread; calls on one Source must not overlap "
          "(docs/python.md, \"Threads\")",
          call));
  }
};

/// The C++ batch path alone, for the benchmark: copies the log into C++ vectors once, then times
/// `repeats` fresh replays of it into freshly created sources, with no Python in the loop.
py::list bench_replay(const py::object& map, const std::vector<std::string>& names, const Columns& columns, int repeats,
                      long long seed, SarsaConfig sarsa) {
  const auto m = to_map(map);
  const ExperienceColumns in = columns.view();
  LoggedExperience log;
  log.episode.assign(in.episode.begin(), in.episode.end());
  log.state.assign(in.state.begin(), in.state.end());
  log.action.assign(in.action.begin(), in.action.end());
  log.reward.assign(in.reward.begin(), in.reward.end());
  log.next_state.assign(in.next_state.begin(), in.next_state.end());
  log.terminated.assign(in.terminated.begin(), in.terminated.end());
  log.truncated.assign(in.truncated.begin(), in.truncated.end());
  log.next_action.assign(in.next_action.begin(), in.next_action.end());
  py::list seconds;
  std::vector<double> times;
  {
    py::gil_scoped_release release;
    for (int r = 0; r < repeats; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      const SourceContext context{m, m->num_actions(), static_cast<std::uint64_t>(seed)};
      for (const std::string& name : names) {
        auto source = registry().create(name, context);
        ExperienceReplay replay(m->num_states(), m->num_actions(), {source.get()}, QSource::replayed_sarsa, sarsa);
        replay.replay(log.columns());
      }
      times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
  }
  for (double t : times) seconds.append(t);
  return seconds;
}

/// Throws ValueError naming the first column of `columns` not given and the first keyword of
/// `unknown` that names no column, listing the columns.
void require_columns(const char* where, std::initializer_list<std::pair<const char*, const py::object&>> columns,
                     const py::kwargs& unknown) {
  std::string names;
  for (const auto& [name, value] : columns) names += (names.empty() ? "" : ", ") + std::string(name);
  names += ", next_action (optional)";
  for (const auto& item : unknown)
    throw py::value_error(fmt::format("{}: '{}' is not a column (the columns: {}; and q=, epsilon=)", where,
                                      py::str(item.first).cast<std::string>(), names));
  for (const auto& [name, value] : columns)
    if (value.is_none())
      throw py::value_error(fmt::format("{}: the column '{}' is missing (the columns: {})", where, name, names));
}

/// require_columns for the seven required columns of a transition log.
void require_log_columns(const char* where, const py::object& episode, const py::object& state,
                         const py::object& action, const py::object& reward, const py::object& next_state,
                         const py::object& terminated, const py::object& truncated, const py::kwargs& unknown) {
  require_columns(where,
                  {{"episode", episode},
                   {"state", state},
                   {"action", action},
                   {"reward", reward},
                   {"next_state", next_state},
                   {"terminated", terminated},
                   {"truncated", truncated}},
                  unknown);
}

/// `subgoal.Source`: a registered source fed with the caller's own experience.
void bind_source_class(py::module_& m) {
  py::class_<PySource>(m, "Source", R"doc(A registered subgoal source fed with your own experience.

Source(name, map, params=None, seed=0, q='sarsa', discount=0.9, schedule='default', epsilon=None,
       epsilon_decay=None, learning_rate=None, learning_rate_decay=None, initial_q=0.0)
name: a name from registered_sources(); params: dict of the source's parameters (docs/sources/).
map: a GridMap, built-in name, map text or a GridEnv - the geometry the source works on.
q='sarsa': the learner view the source sees is a SARSA learner (these settings) replayed on the
stream; with the library's own SARSA as the logging agent it reproduces its Q exactly.
q='caller': pass your own Q table (numpy (states, actions) float64) with every step.
An env without a grid: Source(name, num_states=n, num_actions=k, edges=E) with E an integer
(E, 2) array of state ids, the neighbourhood graph (undirected) that replaces the grid's
neighbourhoods (free-energy phi(s): states within hops < L; NMS: within nms-radius hops).
In 'sarsa' mode a step is applied once its next action is known (next step, next_action=, or
end_episode), so scores() lag one step until then.)doc")
      .def(py::init([](const std::string& name, const py::object& map, const py::object& params, long long seed,
                       const std::string& q, double discount, const std::string& schedule, const py::object& epsilon,
                       const py::object& epsilon_decay, const py::object& learning_rate,
                       const py::object& learning_rate_decay, double initial_q, const py::object& num_states,
                       const py::object& num_actions, const py::object& edges) {
             return std::make_unique<PySource>(
                 name, map, params, seed, q,
                 make_sarsa(discount, schedule, epsilon, epsilon_decay, learning_rate, learning_rate_decay, initial_q),
                 num_states, num_actions, edges);
           }),
           py::arg("name"), py::arg("map") = py::none(), py::arg("params") = py::none(), py::arg("seed") = 0,
           py::arg("q") = "sarsa", py::arg("discount") = 0.9, py::arg("schedule") = "default",
           py::arg("epsilon") = py::none(), py::arg("epsilon_decay") = py::none(),
           py::arg("learning_rate") = py::none(), py::arg("learning_rate_decay") = py::none(),
           py::arg("initial_q") = 0.0, py::kw_only(), py::arg("num_states") = py::none(),
           py::arg("num_actions") = py::none(), py::arg("edges") = py::none())
      .def("begin_episode", &PySource::begin_episode, py::arg("start"), py::arg("q") = py::none(),
           py::arg("epsilon") = py::none(), "Starts an episode in state `start`.")
      .def("observe", &PySource::observe, py::arg("state"), py::arg("action"), py::arg("reward"), py::arg("next_state"),
           py::arg("terminated") = false, py::arg("truncated") = false, py::arg("next_action") = py::none(),
           py::arg("q") = py::none(), py::arg("epsilon") = py::none(),
           "One transition (s, a, r, s', terminated, truncated); next_action: the action chosen in s', if known.")
      .def("end_episode", &PySource::end_episode, "Ends the episode; the source recomputes its subgoals.")
      .def(
          "observe_batch",
          [](PySource& self, const IntArray& episode, const IntArray& state, const IntArray& action,
             const RealArray& reward, const IntArray& next_state, const FlagArray& terminated,
             const FlagArray& truncated, const IntArray& next_action, const py::object& q, const py::object& epsilon,
             const py::kwargs& unknown) {
            // One short message for a missing or misnamed column, not pybind11's list of overloads.
            require_log_columns("observe_batch", episode, state, action, reward, next_state, terminated, truncated,
                                unknown);
            const Columns columns(episode, state, action, reward, next_state, terminated, truncated, next_action);
            self.observe_batch(columns, q, epsilon);
          },
          py::arg("episode") = py::none(), py::arg("state") = py::none(), py::arg("action") = py::none(),
          py::arg("reward") = py::none(), py::arg("next_state") = py::none(), py::arg("terminated") = py::none(),
          py::arg("truncated") = py::none(), py::arg("next_action") = py::none(), py::kw_only(),
          py::arg("q") = py::none(), py::arg("epsilon") = py::none(),
          R"doc(Replays a whole log of numpy columns (one row per transition; episodes contiguous and
increasing). Every episode in it is begun and ended. In q='caller' mode, q is one fixed
(states, actions) table for the whole log. Validated before any work (ValueError naming the row
and column); the GIL is released while it runs.)doc")
      .def("scores", &PySource::scores, "The per-state score map (float64, num_states).")
      .def("subgoals", &PySource::subgoals, "Subgoals after the last ended episode (state ids, ascending).")
      .def_property_readonly("threshold", &PySource::threshold, "Otsu's threshold of the last detection, or None.")
      .def("history", &PySource::history, "The subgoals after each ended episode, one int array per episode.")
      .def("diagnostics", &PySource::diagnostics, "Extra per-state maps by name (e.g. the free-energy choice).")
      .def("q_table", &PySource::q_table, "The replayed SARSA Q table (states, actions).")
      .def("reset", &PySource::reset, "Back to the freshly created state.")
      .def_property_readonly("kernel", &PySource::kernel,
                             "The free-energy source's kernel, 'exact' or 'fast' (kernel='fast' runs the exact one "
                             "where the CPU lacks AVX2 + FMA or SUBGOAL_FAST_KERNEL=off); None for other sources.")
      .def_property_readonly("name", &PySource::name)
      .def_property_readonly("num_states", &PySource::num_states)
      .def_property_readonly("num_actions", &PySource::num_actions)
      .def_property_readonly("episodes", [](const PySource& s) { return s.replay().episodes(); })
      .def_property_readonly("in_episode", [](const PySource& s) { return s.replay().in_episode(); })
      .def_property_readonly("grid_map", &PySource::grid_map, "The GridMap, or None for a state-graph env.")
      .def_property_readonly("edges", &PySource::edges,
                             "A state-graph env's edges (E, 2) int64 (each once, u < v), or None on a grid map.");
}

/// The module functions that run sources: detection runs, replays and scores.
void bind_source_functions(py::module_& m) {
  m.def(
      "record_sarsa_experience",
      [](const py::object& map, double slip, int episodes, long long seed, int max_steps, const std::string& start,
         double discount, const std::string& schedule, const py::object& epsilon, const py::object& epsilon_decay,
         const py::object& learning_rate, const py::object& learning_rate_decay, const std::string& experience,
         const py::object& experience_params) {
        if (seed < 0) throw py::value_error("seed: must be >= 0");
        GridWorldConfig world;
        world.slip = slip;
        world.start = start_mode(start);
        world.validate();
        DetectionRunConfig run;
        run.episodes = episodes;
        run.max_steps = max_steps;
        run.sarsa = make_sarsa(discount, schedule, epsilon, epsilon_decay, learning_rate, learning_rate_decay, 0.0);
        run.experience = make_experience(experience, to_params(experience_params));
        run.validate();
        const auto grid = to_map(map);
        if (grid->motion() == Motion::heading)
          throw ConfigError("map", fmt::format("'{}' has heading motion: record_sarsa_experience runs the compass "
                                               "agent; log a HeadingEnv with your own agent (docs/heading-rooms.md)",
                                               grid->name()));
        const GridWorld env(grid, world);
        return experience_dict(record_sarsa_experience(env, run, static_cast<std::uint64_t>(seed)));
      },
      py::arg("map"), py::arg("slip") = GridWorldConfig{}.slip, py::arg("episodes") = DetectionRunConfig{}.episodes,
      py::arg("seed") = 1, py::arg("max_steps") = 0, py::arg("start") = "map", py::arg("discount") = 0.9,
      py::arg("schedule") = "default", py::arg("epsilon") = py::none(), py::arg("epsilon_decay") = py::none(),
      py::arg("learning_rate") = py::none(), py::arg("learning_rate_decay") = py::none(),
      py::arg("experience") = "task", py::arg("experience_params") = py::none(),
      R"doc(The experience the library's SARSA agent produces in one run of `subgoal detect --seed SEED`
(same settings), as a dict of numpy columns with next_action. `experience` is the protocol of
`subgoal detect --experience` (task, random-walk, random-starts, multi-goal, explorer) and
`experience_params` its parameters as a dict, e.g. {"period": 5}; docs/experience.md. Replayed
through a Source, the log gives the sources exactly what that detect run gives them.)doc");

  m.def(
      "load_transitions", [](const std::string& path) { return experience_dict(load_transitions_csv(path)); },
      py::arg("path"), "Reads a CSV transition log (docs/transitions-format.md) into a dict of numpy columns.");
  m.def(
      "save_transitions",
      [](const std::string& path, const IntArray& episode, const IntArray& state, const IntArray& action,
         const RealArray& reward, const IntArray& next_state, const FlagArray& terminated, const FlagArray& truncated,
         const IntArray& next_action, const py::kwargs& unknown) {
        require_log_columns("save_transitions", episode, state, action, reward, next_state, terminated, truncated,
                            unknown);
        const Columns columns(episode, state, action, reward, next_state, terminated, truncated, next_action);
        const ExperienceColumns view = columns.view();
        const std::size_t n = view.size();
        const auto same = [n](std::size_t k, const char* what) {
          if (k != n)
            throw ExperienceError(std::min(k, n), what, fmt::format("has {} entries, the state column has {}", k, n));
        };
        same(view.episode.size(), "episode");
        same(view.action.size(), "action");
        same(view.reward.size(), "reward");
        same(view.next_state.size(), "next_state");
        same(view.terminated.size(), "terminated");
        same(view.truncated.size(), "truncated");
        if (!view.next_action.empty()) same(view.next_action.size(), "next_action");
        write_file_atomically(path, transitions_to_csv(view));
      },
      py::arg("path"), py::arg("episode") = py::none(), py::arg("state") = py::none(), py::arg("action") = py::none(),
      py::arg("reward") = py::none(), py::arg("next_state") = py::none(), py::arg("terminated") = py::none(),
      py::arg("truncated") = py::none(), py::arg("next_action") = py::none(),
      "Writes numpy columns as a CSV transition log (the format `subgoal detect --transitions` reads).");

  m.def(
      "_bench_replay",
      [](const py::object& map, const std::vector<std::string>& names, const Columns& columns, int repeats,
         long long seed) { return bench_replay(map, names, columns, repeats, seed, SarsaConfig{}); },
      py::arg("map"), py::arg("names"), py::arg("columns"), py::arg("repeats"), py::arg("seed") = 0,
      "Benchmark helper: seconds per repeat of the C++ batch replay of the same log, no Python in the loop.");
}

}  // namespace

void bind_sources(py::module_& m) {
  m.def(
      "registered_sources",
      [] {
        py::list out;
        for (const SourceInfo& e : registry().entries()) out.append(py::make_tuple(e.name, e.summary));
        return out;
      },
      "Every registered source as (name, one-line summary).");
  m.def("fast_kernel_available", &fast_kernel_available,
        "Whether kernel='fast' of the free-energy sources runs the fast kernel here (AVX2 + FMA, and "
        "SUBGOAL_FAST_KERNEL is not 'off'); when False, it runs the exact kernel.");

  py::class_<Columns>(m, "_Columns")
      .def(py::init<IntArray, IntArray, IntArray, RealArray, IntArray, FlagArray, FlagArray, IntArray>());

  bind_source_class(m);
  bind_source_functions(m);
}

}  // namespace subgoal::python
