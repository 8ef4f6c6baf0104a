// Maps, the grid-world env with Gymnasium's reset/step signatures, and the reference generator.
#include <fmt/format.h>

#include "bind_common.hpp"
#include "grid_env.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/experiment.hpp"
#include "subgoal/grid_world.hpp"
#include "subgoal/random.hpp"

namespace subgoal::python {
namespace {

py::array_t<int> coords_of(const GridMap& map) {
  py::array_t<int> out({static_cast<py::ssize_t>(map.num_states()), py::ssize_t{2}});
  auto view = out.mutable_unchecked<2>();
  for (StateId s = 0; s < map.num_states(); ++s) {
    view(s, 0) = map.cell(s).row;
    view(s, 1) = map.cell(s).col;
  }
  return out;
}

py::list groups_of(const GridMap& map) {
  py::list groups;
  for (const auto& g : map.bottleneck_groups()) groups.append(to_numpy(g));
  return groups;
}

/// The generator, maps and their loading.
void bind_maps(py::module_& m) {
  py::class_<Rng>(m, "Rng", "The library's reference generator (xoshiro256** seeded through splitmix64).")
      .def(py::init([](long long seed) {
             if (seed < 0) throw py::value_error("seed: must be >= 0");
             return Rng(static_cast<std::uint64_t>(seed));
           }),
           py::arg("seed") = 0)
      .def("uniform", &Rng::uniform, "A uniform float in [0, 1).")
      .def(
          "below",
          [](Rng& r, int n) {
            if (n < 1) throw py::value_error("below: n must be >= 1");
            return r.below(n);
          },
          py::arg("n"), "A uniform integer in [0, n) as floor(uniform() * n).")
      .def("below4", &Rng::below4, "A uniform integer in {0, 1, 2, 3} (the top two bits).")
      .def("next", &Rng::next, "The next raw 64-bit output.");

  py::class_<GridMap, std::shared_ptr<GridMap>>(m, "GridMap", "A parsed grid map (docs/map-format.md).")
      .def_static(
          "parse", [](const std::string& text, const std::string& name) { return GridMap::parse(text, name); },
          py::arg("text"), py::arg("name") = "<map text>", "Parses map text; ValueError with line:column on errors.")
      .def_static("load", &GridMap::load, py::arg("path"), "Reads and parses a map file.")
      .def_static(
          "builtin", [](const std::string& name) { return load_benchmark_room(name); }, py::arg("name"),
          "A built-in room by versioned name or alias, e.g. 'four-rooms-v1' or 'four-rooms'.")
      .def_property_readonly("rows", &GridMap::rows)
      .def_property_readonly("cols", &GridMap::cols)
      .def_property_readonly("num_states", &GridMap::num_states)
      .def_property_readonly("num_actions", &GridMap::num_actions)
      .def_property_readonly("name", &GridMap::name)
      .def_property_readonly("start", &GridMap::start)
      .def_property_readonly("goal", &GridMap::goal)
      .def_property_readonly("episode_cap", &GridMap::episode_cap, "The map's cap directive, 0 when none.")
      .def(
          "cell",
          [](const GridMap& g, long long s) {
            const Cell c = g.cell(checked_state(s, g.num_states(), "state"));
            return py::make_tuple(c.row, c.col);
          },
          py::arg("state"), "(row, col) of a state id.")
      .def(
          "state_at",
          [](const GridMap& g, int row, int col) -> py::object {
            const auto s = g.state_at({row, col});
            return s ? py::object(py::int_(*s)) : py::object(py::none());
          },
          py::arg("row"), py::arg("col"), "The state id of a free cell, None for walls and outside the map.")
      .def("is_wall",
           [](const GridMap& g, int row, int col) {
             return g.is_wall({row, col});
           })
      .def("coords", &coords_of, "(num_states, 2) int array of (row, col) per state id.")
      .def("bottleneck_groups", &groups_of, "The ground truth: one int array of state ids per doorway.")
      .def("to_text", &GridMap::to_text)
      .def(
          "with_goal",
          [](const GridMap& g, int row, int col) {
            return g.with_goal({row, col});
          },
          py::arg("row"), py::arg("col"))
      .def("__repr__", [](const GridMap& g) {
        return fmt::format("<GridMap {} {}x{}, {} states>", g.name(), g.rows(), g.cols(), g.num_states());
      });

  m.def(
      "benchmark_rooms",
      [] {
        py::list rooms;
        for (const auto& r : benchmark_rooms())
          rooms.append(py::make_tuple(std::string(r.name), std::string(r.alias), std::string(r.summary)));
        return rooms;
      },
      "The built-in rooms as (versioned name, alias, summary).");
}

/// `subgoal.GridEnv`: the library's grid world, stepped from Python.
void bind_grid_env(py::module_& m) {
  py::class_<GridEnv>(m, "GridEnv",
                      R"doc(A grid world with Gymnasium's API: reset(seed=None, options=None) -> (obs, info),
step(action) -> (obs, reward, terminated, truncated, info). Observations are state ids.

GridEnv(map, slip=0.33, step_reward=-1, goal_reward=10, wall_reward=-10, start='map',
        max_episode_steps=-1)
map: a GridMap, a built-in name ('four-rooms') or map text. start: 'map' or 'random-corner'.
max_episode_steps: the time limit that sets truncated (Gymnasium's TimeLimit); -1 = the map's
cap (100 when it has none, as `subgoal detect`), 0 = none. An env never seeded uses seed 0.)doc")
      .def(py::init([](const py::object& map, double slip, double step_reward, double goal_reward, double wall_reward,
                       const std::string& start, int max_episode_steps) {
             GridWorldConfig c;
             c.slip = slip;
             c.step_reward = step_reward;
             c.goal_reward = goal_reward;
             c.wall_reward = wall_reward;
             if (start == "map")
               c.start = StartMode::map_start;
             else if (start == "random-corner")
               c.start = StartMode::random_corner;
             else
               throw ConfigError("start", fmt::format("'{}' is not 'map' or 'random-corner'", start));
             c.validate();
             return GridEnv(to_map(map), c, max_episode_steps);
           }),
           py::arg("map"), py::arg("slip") = GridWorldConfig{}.slip,
           py::arg("step_reward") = GridWorldConfig{}.step_reward,
           py::arg("goal_reward") = GridWorldConfig{}.goal_reward,
           py::arg("wall_reward") = GridWorldConfig{}.wall_reward, py::arg("start") = "map",
           py::arg("max_episode_steps") = -1)
      .def("reset", &GridEnv::reset, py::kw_only(), py::arg("seed") = py::none(), py::arg("options") = py::none())
      .def("step", &GridEnv::step, py::arg("action"))
      .def(
          "use_rng",
          [](GridEnv& e, const py::object& rng) {
            if (!py::isinstance<Rng>(rng)) throw py::type_error("use_rng: expected a subgoal.Rng");
            e.use_rng(rng);
          },
          py::arg("rng"),
          "Draw from this subgoal.Rng (shared, e.g. with an OptionsWrapper and a learner) instead of the env's own; "
          "reset(seed=) then reseeds it.")
      .def_property_readonly("num_states", [](const GridEnv& e) { return e.world().num_states(); })
      .def_property_readonly("num_actions", [](const GridEnv& e) { return e.world().num_actions(); })
      .def_property_readonly("max_episode_steps", &GridEnv::max_steps)
      .def_property_readonly("state", &GridEnv::state, "The current state id.")
      .def_property_readonly(
          "grid_map", [](const GridEnv& e) { return e.world().map(); }, "The env's GridMap.")
      .def_property_readonly("slip", [](const GridEnv& e) { return e.world().config().slip; })
      .def(
          "state_to_cell",
          [](const GridEnv& e, long long s) {
            const Cell c = e.world().map().cell(checked_state(s, e.world().num_states(), "state"));
            return py::make_tuple(c.row, c.col);
          },
          py::arg("state"))
      .def(
          "cell_to_state",
          [](const GridEnv& e, int row, int col) {
            const auto s = e.world().map().state_at({row, col});
            if (!s) throw py::value_error(fmt::format("cell ({}, {}) is a wall or outside the map", row, col));
            return *s;
          },
          py::arg("row"), py::arg("col"))
      .def(
          "ground_truth", [](const GridEnv& e) { return groups_of(e.world().map()); },
          "The map's bottleneck groups: one int array of state ids per doorway.")
      .def(
          "outcomes",
          [](const GridEnv& e, long long s, long long a) {
            py::list out;
            for (const Outcome& o : e.world().outcomes(checked_state(s, e.world().num_states(), "state"),
                                                       checked_action(a, e.world().num_actions(), "action")))
              out.append(py::make_tuple(o.probability, o.next_state, o.reward, o.terminated));
            return out;
          },
          py::arg("state"), py::arg("action"),
          "Gymnasium's P[s][a]: a list of (probability, next_state, reward, terminated).");
}

}  // namespace

void bind_envs(py::module_& m) {
  bind_maps(m);
  bind_grid_env(m);
}

}  // namespace subgoal::python
