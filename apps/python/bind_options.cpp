// Options from subgoals, option objects as numpy arrays and callables, their JSON files, and the
// library's hierarchical learners, driven step by step from Python.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include "bind_common.hpp"
#include "grid_env.hpp"

#include "subgoal/episode.hpp"
#include "subgoal/options/build.hpp"
#include "subgoal/options/learners.hpp"
#include "subgoal/options/option.hpp"
#include "subgoal/options/option_io.hpp"
#include "subgoal/options/option_policy.hpp"

namespace subgoal::python {
namespace {
using namespace subgoal::options;

std::string_view end_name(OptionEnd end) {
  switch (end) {
    case OptionEnd::option_terminated:
      return "option_terminated";
    case OptionEnd::episode_terminated:
      return "episode_terminated";
    case OptionEnd::step_limit:
      return "step_limit";
  }
  return "?";
}

/// The export record of `OptionSet.save` / `to_json`: the slip (given, else the env's when `map`
/// is an env, else not recorded), the source with its parameters and settings as strings, and
/// the per-option values (a sequence of arrays, one per subgoal option) when given.
OptionExportInfo export_info(const py::object& map, const py::object& slip, const std::string& source,
                             const py::object& parameters, const py::object& settings, const py::object& values) {
  OptionExportInfo info;
  if (!slip.is_none())
    info.slip = slip.cast<double>();
  else if (py::hasattr(map, "slip"))
    info.slip = map.attr("slip").cast<double>();
  info.provenance.producer = "python";
  info.provenance.name = source;
  info.provenance.parameters = to_params(parameters);
  info.provenance.settings = to_params(settings);
  if (!values.is_none())
    for (const py::handle& v : values) {
      const auto column = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(v);
      if (!column || column.ndim() != 1) throw py::value_error("values: expected one 1-D array per option");
      info.values.emplace_back(column.data(), column.data() + column.size());
    }
  return info;
}

py::array_t<double> policy_table(const Option& o) {
  py::array_t<double> out({static_cast<py::ssize_t>(o.num_states()), static_cast<py::ssize_t>(o.num_actions())});
  for (StateId s = 0; s < o.num_states(); ++s) {
    const auto row = o.policy_row(s);
    std::copy(row.begin(), row.end(), out.mutable_data() + s * o.num_actions());
  }
  return out;
}

py::array_t<bool> initiation_mask(const Option& o) {
  py::array_t<bool> out(o.num_states());
  for (StateId s = 0; s < o.num_states(); ++s) out.mutable_data()[s] = o.can_start(s);
  return out;
}

std::vector<Transition> transitions_of(const py::handle& state, const py::handle& action, const py::handle& reward,
                                       const py::handle& next_state, const py::handle& terminated,
                                       const py::handle& truncated, int num_states, int num_actions) {
  const auto s = int_column(state, "state"), a = int_column(action, "action"),
             s2 = int_column(next_state, "next_state");
  const auto r = real_column(reward, "reward");
  const auto term = flag_column(terminated, "terminated"), trunc = flag_column(truncated, "truncated");
  const py::ssize_t n = s.size();
  if (a.size() != n || s2.size() != n || r.size() != n || term.size() != n || trunc.size() != n)
    throw py::value_error("state, action, reward, next_state, terminated and truncated must have the same length");
  std::vector<Transition> log;
  log.reserve(static_cast<std::size_t>(n));
  for (py::ssize_t i = 0; i < n; ++i) {
    const auto row = fmt::format("row {}: ", i);
    log.push_back({checked_state(s.data()[i], num_states, (row + "state").c_str()),
                   checked_action(a.data()[i], num_actions, (row + "action").c_str()), r.data()[i],
                   checked_state(s2.data()[i], num_states, (row + "next_state").c_str()), term.data()[i] != 0,
                   trunc.data()[i] != 0});
    if (!std::isfinite(log.back().reward)) throw py::value_error(row + "reward is not a finite number");
  }
  return log;
}

OptionPolicyConfig policy_config(double discount, double learning_rate, int replay_passes) {
  OptionPolicyConfig c;
  c.discount = discount;
  c.learning_rate = learning_rate;
  c.replay_passes = replay_passes;
  c.validate();
  return c;
}

/// The options themselves: transition counts, an option, an option set.
void bind_option_types(py::module_& m) {
  // The library's one observed-transition graph (C++ TransitionCounts), named for what Python users build.
  py::class_<TransitionCounts>(
      m, "TransitionGraph",
      "The observed transition graph: an arc s -> s' for every distinct transition with s' != s "
      "(with its count); self-transitions are counted apart.")
      .def(py::init([](int num_states) {
             if (num_states < 1) throw py::value_error("num_states must be at least 1");
             return TransitionCounts(num_states);
           }),
           py::arg("num_states"))
      .def_static(
          "from_model", [](const GridEnv& env) { return model_transition_counts(env.world()); }, py::arg("env"),
          "Every transition the GridEnv's model allows.")
      .def(
          "add",
          [](TransitionCounts& g, long long s, long long s2) {
            g.add(checked_state(s, g.num_states(), "state"), checked_state(s2, g.num_states(), "next_state"));
          },
          py::arg("state"), py::arg("next_state"))
      .def(
          "add_batch",
          [](TransitionCounts& g, const IntArray& state, const IntArray& next_state) {
            const auto s = int_column(state, "state"), s2 = int_column(next_state, "next_state");
            if (s.size() != s2.size()) throw py::value_error("state and next_state must have the same length");
            for (py::ssize_t i = 0; i < s.size(); ++i) {
              checked_state(s.data()[i], g.num_states(), "state");
              checked_state(s2.data()[i], g.num_states(), "next_state");
            }
            for (py::ssize_t i = 0; i < s.size(); ++i)
              g.add(static_cast<StateId>(s.data()[i]), static_cast<StateId>(s2.data()[i]));
          },
          py::arg("state"), py::arg("next_state"), "Adds every (state[i], next_state[i]) transition.")
      .def_property_readonly("num_states", &TransitionCounts::num_states)
      .def_property_readonly("num_edges", &TransitionCounts::num_arcs)
      .def(
          "successors",
          [](const TransitionCounts& g, long long s) {
            std::vector<StateId> out;
            for (const auto& arc : g.arcs(checked_state(s, g.num_states(), "state"))) out.push_back(arc.to);
            std::sort(out.begin(), out.end());
            return to_numpy(out);
          },
          py::arg("state"), "The states observed after `state` (other than itself), ascending.")
      .def(
          "visited",
          [](const TransitionCounts& g, long long s) { return g.visited(checked_state(s, g.num_states(), "state")); },
          py::arg("state"));

  py::class_<Option>(m, "Option",
                     R"doc(An option (Sutton, Precup & Singh 1999): initiation set, policy pi(a|s), termination beta(s).
As arrays: initiation_set, initiation_mask, termination_probabilities, policy_table.
As callables: can_start(s), termination(s), policy(s), act(s, rng), terminates(s, rng).)doc")
      .def(py::init([](const std::string& name, const IntArray& initiation, const RealArray& termination,
                       const RealArray& policy, StateId subgoal) {
             const auto beta = real_column(termination, "termination");
             const auto n = static_cast<py::ssize_t>(beta.size());
             const py::array pol = py::array::ensure(policy);
             if (!pol || pol.ndim() != 2 || pol.shape(0) != n)
               throw py::value_error("policy: expected shape (num_states, num_actions)");
             const auto table = real_table(policy, "policy", n, pol.shape(1));
             const auto init = int_column(initiation, "initiation");
             std::vector<StateId> ids;
             for (py::ssize_t i = 0; i < init.size(); ++i)
               ids.push_back(checked_state(init.data()[i], static_cast<int>(n), "initiation state"));
             return Option(name, ids, std::vector<double>(beta.data(), beta.data() + n),
                           std::vector<double>(table.data(), table.data() + table.size()), static_cast<int>(n),
                           static_cast<int>(pol.shape(1)), subgoal);
           }),
           py::arg("name"), py::arg("initiation"), py::arg("termination"), py::arg("policy"), py::arg("subgoal") = -1)
      .def_property_readonly("name", &Option::name)
      .def_property_readonly("subgoal", &Option::subgoal)
      .def_property_readonly("is_primitive", &Option::is_primitive)
      .def_property_readonly("primitive_action", &Option::primitive_action)
      .def_property_readonly("num_states", &Option::num_states)
      .def_property_readonly("num_actions", &Option::num_actions)
      .def_property_readonly("initiation_set", [](const Option& o) { return to_numpy(o.initiation_set()); })
      .def_property_readonly("initiation_mask", &initiation_mask)
      .def_property_readonly("termination_probabilities",
                             [](const Option& o) { return to_numpy(o.termination_probabilities()); })
      .def_property_readonly("policy_table", &policy_table, "pi(a|s) as a (num_states, num_actions) array.")
      .def(
          "can_start",
          [](const Option& o, long long s) { return o.can_start(checked_state(s, o.num_states(), "state")); },
          py::arg("state"))
      .def(
          "termination",
          [](const Option& o, long long s) { return o.termination(checked_state(s, o.num_states(), "state")); },
          py::arg("state"), "beta(s).")
      .def(
          "policy",
          [](const Option& o, long long s) {
            const auto row = o.policy_row(checked_state(s, o.num_states(), "state"));
            return to_numpy(std::vector<double>(row.begin(), row.end()));
          },
          py::arg("state"), "pi(.|s).")
      .def(
          "greedy_actions",
          [](const Option& o, long long s) {
            return to_numpy(o.greedy_actions(checked_state(s, o.num_states(), "state")));
          },
          py::arg("state"))
      .def(
          "act",
          [](const Option& o, long long s, Rng& rng) { return o.act(checked_state(s, o.num_states(), "state"), rng); },
          py::arg("state"), py::arg("rng"), "Draws an action from pi(.|s).")
      .def(
          "terminates",
          [](const Option& o, long long s, Rng& rng) {
            return o.terminates(checked_state(s, o.num_states(), "state"), rng);
          },
          py::arg("state"), py::arg("rng"), "Draws whether the option ends on arriving in s.")
      .def("__repr__",
           [](const Option& o) { return fmt::format("<Option {} |I|={}>", o.name(), o.initiation_set().size()); });
}

void bind_option_set(py::module_& m) {
  py::class_<OptionSet>(m, "OptionSet", "Primitives (ids 0..num_actions-1) then the subgoal options.")
      .def(py::init<int, int>(), py::arg("num_states"), py::arg("num_actions"))
      .def("add", &OptionSet::add, py::arg("option"), "Appends an option; returns its id.")
      .def("__len__", &OptionSet::size)
      .def(
          "__getitem__",
          [](OptionSet& set, long long o) -> Option& {
            if (o < 0) o += set.size();
            if (o < 0 || o >= set.size())
              throw py::index_error(fmt::format("option {} outside [0, {})", o, set.size()));
            return set[static_cast<OptionId>(o)];
          },
          py::return_value_policy::reference_internal)
      .def_property_readonly("num_states", &OptionSet::num_states)
      .def_property_readonly("num_actions", &OptionSet::num_actions)
      .def_property_readonly("num_extended", &OptionSet::num_extended)
      .def(
          "available",
          [](const OptionSet& set, long long s) {
            std::vector<OptionId> out;
            set.available(checked_state(s, set.num_states(), "state"), out);
            return to_numpy(out);
          },
          py::arg("state"), "Ids of the options that can start in s.")
      .def(
          "to_json",
          [](const OptionSet& set, const py::object& map, const py::object& slip, const std::string& source,
             const py::object& parameters, const py::object& settings, const py::object& values) {
            return options_to_json(set, *to_map(map), export_info(map, slip, source, parameters, settings, values));
          },
          py::arg("map"), py::kw_only(), py::arg("slip") = py::none(), py::arg("source") = "unspecified",
          py::arg("parameters") = py::none(), py::arg("settings") = py::none(), py::arg("values") = py::none(),
          "The exported JSON (docs/options-format.md). slip defaults to the env's when `map` is an env.")
      .def_static(
          "from_json",
          [](const std::string& text, const py::object& map) {
            if (map.is_none()) return options_from_json(text, "<options>");
            const auto grid = to_map(map);
            return options_from_json(text, "<options>", grid.get());
          },
          py::arg("text"), py::arg("map") = py::none())
      .def(
          "save",
          [](const OptionSet& set, const std::string& path, const py::object& map, const py::object& slip,
             const std::string& source, const py::object& parameters, const py::object& settings,
             const py::object& values) {
            save_options(path, set, *to_map(map), export_info(map, slip, source, parameters, settings, values));
          },
          py::arg("path"), py::arg("map"), py::kw_only(), py::arg("slip") = py::none(),
          py::arg("source") = "unspecified", py::arg("parameters") = py::none(), py::arg("settings") = py::none(),
          py::arg("values") = py::none(), "Writes to_json(...) to path atomically.")
      .def_static(
          "load",
          [](const std::string& path, const py::object& map) {
            if (map.is_none()) return load_options(path);
            const auto grid = to_map(map);
            return load_options(path, grid.get());
          },
          py::arg("path"), py::arg("map") = py::none())
      .def("__eq__", [](const OptionSet& a, const OptionSet& b) { return a == b; });
}

/// `build_options`: options from subgoals on an observed graph, for one goal, a goal set or none.
void bind_build_options(py::module_& m) {
  m.def(
      "build_options",
      [](const IntArray& subgoals, const TransitionCounts& graph, const py::object& goal, int num_actions,
         const std::string& initiation, int nearest_k, const std::string& construction) {
        OptionBuildConfig c;
        c.initiation = parse_initiation_kind(initiation);
        c.nearest_k = nearest_k;
        c.construction = parse_option_construction(construction);
        const auto ids = int_column(subgoals, "subgoals");
        SubgoalList list;
        for (py::ssize_t i = 0; i < ids.size(); ++i)
          list.push_back(checked_state(ids.data()[i], graph.num_states(), "subgoal"));
        // The goal: one state id, several (a goal cell under every heading), or None (unknown).
        std::vector<StateId> goals;
        if (py::isinstance<py::int_>(goal)) {
          goals.push_back(checked_state(goal.cast<long long>(), graph.num_states(), "goal"));
        } else if (!goal.is_none()) {
          const auto column = int_column(goal, "goal");
          for (py::ssize_t i = 0; i < column.size(); ++i)
            goals.push_back(checked_state(column.data()[i], graph.num_states(), "goal"));
        }
        BuiltOptions built = build_options(list, graph, std::span<const StateId>(goals), num_actions, c);
        py::dict info;
        info["built"] = to_numpy(built.built);
        info["skipped_goal"] = to_numpy(built.skipped_goal);
        info["skipped_empty"] = to_numpy(built.skipped_empty);
        return py::make_tuple(std::move(built.options), info);
      },
      py::arg("subgoals"), py::arg("graph"), py::arg("goal").none(true), py::arg("num_actions"),
      py::arg("initiation") = "region", py::arg("nearest_k") = 25, py::arg("construction") = "sutton-1999",
      R"doc(One option per subgoal, initiation sets by 'region' or 'nearest' (k states) on the graph, or one per
room and subgoal next to it ('room': Sutton, Precup & Singh's two options per room).

goal is the task's goal: one state id, a sequence of state ids (a goal made of several states, such
as one cell under every heading), or None when the options are built for tasks not known yet.
construction 'sutton-1999' (the default) ignores the goal: every subgoal gets its option and the
goal is an ordinary state; 'goal-excluding' skips a subgoal that is a goal state and keeps every
goal state out of the initiation sets and the paths to the subgoals.
Returns (OptionSet, info) with info['built'], ['skipped_goal'], ['skipped_empty']. Policies start
uniform: plan_option_policies (task-independent by default) or learn_option_policies set them.)doc");
}

/// Building options from subgoals, their policies, the file format.
void bind_option_building(py::module_& m) {
  m.def(
      "load_options",
      [](const std::string& path, const py::object& map) {
        if (map.is_none()) return load_options(path);
        const auto grid = to_map(map);
        return load_options(path, grid.get());
      },
      py::arg("path"), py::arg("map") = py::none(),
      "Reads an options file (docs/options-format.md; versions 2 and 1) into an OptionSet: the "
      "primitives, then the Option objects. Raises ValueError naming the field that is wrong.");
  m.def(
      "load_option_file",
      [](const std::string& path) {
        OptionFile file = load_option_file(path);
        py::dict out;
        out["format_version"] = file.format_version;
        out["map"] = GridMap(*file.map);
        out["slip"] = std::isnan(file.info.slip) ? py::object(py::none()) : py::object(py::float_(file.info.slip));
        py::dict source;
        source["producer"] = file.info.provenance.producer;
        source["name"] = file.info.provenance.name;
        source["parameters"] = file.info.provenance.parameters;
        source["settings"] = file.info.provenance.settings;
        out["source"] = source;
        if (file.info.values.empty()) {
          out["values"] = py::none();
        } else {
          py::list values;
          for (const auto& v : file.info.values) values.append(to_numpy(v));
          out["values"] = values;
        }
        out["options"] = std::move(file.options);
        return out;
      },
      py::arg("path"),
      "Reads a version 2 options file with everything it records: a dict with format_version, map "
      "(GridMap), slip (None when not recorded), source (producer, name, parameters, settings), "
      "options (OptionSet) and values (a numpy array per option, or None).");

  bind_build_options(m);

  m.def(
      "oracle_subgoals", [](const GridEnv& env) { return to_numpy(oracle_subgoals(env.world())); }, py::arg("env"),
      "The ground-truth subgoals of a GridEnv's map (one per doorway).");

  py::class_<OptionPolicyLearner>(m, "OptionPolicyValues", "Pseudo-reward Q tables of the subgoal options' policies.")
      .def(
          "q",
          [](const OptionPolicyLearner& l, int option, long long s, int a) {
            return l.q(option, static_cast<StateId>(s), a);
          },
          py::arg("option"), py::arg("state"), py::arg("action"));

  m.def(
      "plan_option_policies",
      [](const GridEnv& env, OptionSet& options, double discount, bool task_independent) {
        if (task_independent)
          plan_option_policies(TaskIndependentModel(env.world()), options, policy_config(discount, 0.1, 10));
        else
          plan_option_policies(env.world(), options, policy_config(discount, 0.1, 10));
      },
      py::arg("env"), py::arg("options"), py::arg("discount") = 0.95, py::kw_only(), py::arg("task_independent") = true,
      "Sets every subgoal option's policy by value iteration on the GridEnv's model (in place). "
      "task_independent=True (the default) plans on the map's dynamics with the goal an ordinary cell, so the "
      "options do not know the task; False plans for the env's own task (the goal ends the option's way there).");
  m.def(
      "learn_option_policies",
      [](OptionSet& options, const IntArray& state, const IntArray& action, const RealArray& reward,
         const IntArray& next_state, const FlagArray& terminated, const FlagArray& truncated, double discount,
         double learning_rate, int replay_passes) {
        const auto log = transitions_of(state, action, reward, next_state, terminated, truncated, options.num_states(),
                                        options.num_actions());
        return learn_option_policies(options, log, policy_config(discount, learning_rate, replay_passes));
      },
      py::arg("options"), py::arg("state"), py::arg("action"), py::arg("reward"), py::arg("next_state"),
      py::arg("terminated"), py::arg("truncated"), py::arg("discount") = 0.95, py::arg("learning_rate") = 0.1,
      py::arg("replay_passes") = 10,
      "Learns the subgoal options' policies by pseudo-reward Q-learning over logged transitions (in place).");

  m.def(
      "execute_option",
      [](const GridEnv& env, const Option& option, long long s, Rng& rng, double discount, int max_steps) {
        const OptionOutcome o = execute_option(env.world(), option, checked_state(s, env.world().num_states(), "state"),
                                               rng, discount, max_steps);
        return py::make_tuple(o.next_state, o.discounted_return, o.duration, std::string(end_name(o.ended_by)));
      },
      py::arg("env"), py::arg("option"), py::arg("state"), py::arg("rng"), py::arg("discount"), py::arg("max_steps"),
      "Runs an option on the GridEnv's model from s: (next_state, discounted_return, duration, ended_by).");

  m.def("learner_names", [] {
    std::vector<std::string> out;
    for (auto n : learner_names()) out.emplace_back(n);
    return out;
  });

  m.def(
      "_run_option_learner_cxx",
      [](const GridEnv& env, const OptionSet& options, const std::string& kind, int episodes, long long seed,
         int max_steps, double discount) {
        OptionLearnerConfig c;
        c.kind = parse_learner(kind);
        c.sarsa.discount = discount;
        c.learn_option_policies = false;
        OptionLearner learner(options, c);
        Rng rng(static_cast<std::uint64_t>(seed));
        for (int e = 0; e < episodes; ++e) run_episode(env.world(), learner, rng, max_steps);
        const QTableView v = learner.view();
        py::array_t<double> out({static_cast<py::ssize_t>(v.num_states), static_cast<py::ssize_t>(v.num_actions)});
        std::copy(v.values, v.values + v.num_states * v.num_actions, out.mutable_data());
        return out;
      },
      py::arg("env"), py::arg("options"), py::arg("kind"), py::arg("episodes"), py::arg("seed"), py::arg("max_steps"),
      py::arg("discount") = 0.9,
      "Test helper: the library's C++ loop (run_episode, one generator) with an OptionLearner; returns Q.");
}

/// The learners over primitives and options.
void bind_option_learner(py::module_& m) {
  py::class_<OptionLearner>(m, "OptionLearner", R"doc(The library's learners over primitives + options.

OptionLearner(options, kind='intra-option-sarsa', discount=0.9, schedule='default', epsilon=None,
              epsilon_decay=None, learning_rate=None, learning_rate_decay=None, initial_q=0.0,
              learn_option_policies=True, option_values=None, use='actions', interrupt=False)
kind: 'intra-option-sarsa', 'intra-option-q', 'smdp-sarsa' or 'smdp-q'. use: 'actions' (options beside the
primitives), 'exploration' (options only in exploratory picks) or 'options-only'; interrupt=True stops an
option where choosing afresh is worth more (needs act/learn, not choose_option). The learner executes options
itself and returns primitive actions from act(); drive it with subgoal.run_episode(env, learner, rng)
or by hand in the library's order: act(s), env.step, act(s') unless terminated, learn(...).)doc")
      .def(py::init([](const OptionSet& options, const std::string& kind, double discount, const std::string& schedule,
                       const py::object& epsilon, const py::object& epsilon_decay, const py::object& learning_rate,
                       const py::object& learning_rate_decay, double initial_q, bool learn_policies,
                       const py::object& option_values, const std::string& use, bool interrupt) {
             OptionLearnerConfig c;
             c.kind = parse_learner(kind);
             c.sarsa =
                 make_sarsa(discount, schedule, epsilon, epsilon_decay, learning_rate, learning_rate_decay, initial_q);
             c.learn_option_policies = learn_policies;
             c.use = parse_option_use(use);
             c.interrupt = interrupt;
             if (option_values.is_none()) return OptionLearner(options, c);
             return OptionLearner(options, c, option_values.cast<const OptionPolicyLearner&>());
           }),
           py::arg("options"), py::arg("kind") = "intra-option-sarsa", py::arg("discount") = 0.9,
           py::arg("schedule") = "default", py::arg("epsilon") = py::none(), py::arg("epsilon_decay") = py::none(),
           py::arg("learning_rate") = py::none(), py::arg("learning_rate_decay") = py::none(),
           py::arg("initial_q") = 0.0, py::arg("learn_option_policies") = true, py::arg("option_values") = py::none(),
           py::arg("use") = "actions", py::arg("interrupt") = false)
      .def(
          "begin_episode",
          [](OptionLearner& l, long long s) {
            l.begin_episode(checked_state(s, l.options().num_states(), "start state"));
          },
          py::arg("start"))
      .def(
          "act",
          [](OptionLearner& l, long long s, Rng& rng) {
            return l.act(checked_state(s, l.options().num_states(), "state"), rng);
          },
          py::arg("state"), py::arg("rng"))
      .def(
          "learn",
          [](OptionLearner& l, long long s, long long a, double r, long long s2, bool terminated, bool truncated,
             long long next_action) {
            const int n = l.options().num_states(), na = l.options().num_actions();
            if (!std::isfinite(r)) throw py::value_error("reward is not a finite number");
            if (terminated && next_action != -1) throw py::value_error("next_action must be -1 at a terminated step");
            if (!terminated) checked_action(next_action, na, "next_action");
            l.learn({checked_state(s, n, "state"), checked_action(a, na, "action"), r,
                     checked_state(s2, n, "next_state"), terminated, truncated},
                    static_cast<ActionId>(next_action));
          },
          py::arg("state"), py::arg("action"), py::arg("reward"), py::arg("next_state"), py::arg("terminated"),
          py::arg("truncated"), py::arg("next_action"))
      .def("end_episode", &OptionLearner::end_episode)
      .def(
          "choose_option",
          [](OptionLearner& l, long long s, Rng& rng) {
            return l.choose_option(checked_state(s, l.options().num_states(), "state"), rng);
          },
          py::arg("state"), py::arg("rng"),
          "Decision-level use (a loop over an OptionsWrapper): the option (wrapper action) to run from state.")
      .def(
          "learn_option",
          [](OptionLearner& l, const py::list& steps, const std::string& ended_by, long long next_option, Rng& rng,
             bool terminated, bool truncated) {
            using End = OptionLearner::OptionEnd;
            End end;
            if (ended_by == "episode_terminated")
              end = End::terminated;
            else if (ended_by == "truncated")
              end = End::truncated;
            else if (ended_by == "option_terminated" || ended_by == "primitive" || ended_by == "step_limit" ||
                     ended_by == "interrupted")
              end = End::ended;
            else
              throw py::value_error(
                  fmt::format("ended_by: '{}' is not one of primitive, option_terminated, episode_terminated, "
                              "truncated, step_limit, interrupted",
                              ended_by));
            if (terminated) end = End::terminated;  // e.g. a primitive that reached the goal
            const int n = l.options().num_states(), na = l.options().num_actions();
            std::vector<Transition> ts;
            for (std::size_t i = 0; i < steps.size(); ++i) {
              const auto row = steps[i].cast<py::tuple>();
              if (row.size() != 4) throw py::value_error(fmt::format("steps[{}]: expected (s, a, r, s2)", i));
              const double r = row[2].cast<double>();
              if (!std::isfinite(r)) throw py::value_error(fmt::format("steps[{}]: reward is not finite", i));
              const bool last = i + 1 == steps.size();
              ts.push_back({checked_state(row[0].cast<long long>(), n, "state"),
                            checked_action(row[1].cast<long long>(), na, "action"), r,
                            checked_state(row[3].cast<long long>(), n, "next_state"), last && end == End::terminated,
                            last && truncated});
            }
            OptionId next = no_option;
            if (end != End::terminated)
              next = static_cast<OptionId>(checked_state(next_option, l.options().size(), "next_option"));
            l.learn_option(ts, end, next, rng);
          },
          py::arg("steps"), py::arg("ended_by"), py::arg("next_option"), py::arg("rng"), py::arg("terminated") = false,
          py::arg("truncated") = false,
          R"doc(The updates for the option the wrapper just ran: steps = info['steps'] (its primitive
(s, a, r, s2) steps), ended_by = info['ended_by'], next_option = choose_option(s2) (-1 when the
episode terminated), terminated / truncated = the wrapper's flags. See subgoal.run_option_episode.)doc")
      .def(
          "q_table",
          [](const OptionLearner& l) {
            const QTableView v = l.view();
            py::array_t<double> out({static_cast<py::ssize_t>(v.num_states), static_cast<py::ssize_t>(v.num_actions)});
            std::copy(v.values, v.values + v.num_states * v.num_actions, out.mutable_data());
            return out;
          },
          "Q(s, o) as a (num_states, num_options) array.")
      .def_property_readonly("current_option", &OptionLearner::current_option)
      .def_property_readonly(
          "options", [](const OptionLearner& l) { return l.options(); }, "A copy of the option set.")
      .def_property_readonly("epsilon", &OptionLearner::epsilon)
      .def_property_readonly("episode", &OptionLearner::episode)
      .def_property_readonly("option_starts", [](const OptionLearner& l) { return to_numpy(l.option_starts()); })
      .def(
          "available",
          [](const OptionLearner& l, long long s) {
            const auto ids = l.available(checked_state(s, l.options().num_states(), "state"));
            return to_numpy(std::vector<OptionId>(ids.begin(), ids.end()));
          },
          py::arg("state"),
          "The options this learner offers in s (use='options-only' leaves out the primitives where an option "
          "starts).");
}

}  // namespace

void bind_options(py::module_& m) {
  bind_option_types(m);
  bind_option_set(m);
  bind_option_building(m);
  bind_option_learner(m);
}

}  // namespace subgoal::python
