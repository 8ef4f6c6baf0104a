// Maps, the grid-world env with Gymnasium's reset/step signatures, and the reference generator.
#include <fmt/format.h>

#include "bind_common.hpp"
#include "grid_env.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/experiment.hpp"
#include "subgoal/grid_world.hpp"
#include "subgoal/heading_world.hpp"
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

py::list groups_of(const std::vector<std::vector<StateId>>& state_groups) {
  py::list groups;
  for (const auto& g : state_groups) groups.append(to_numpy(g));
  return groups;
}

py::list groups_of(const GridMap& map) { return groups_of(map.bottleneck_groups()); }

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
      .def(
          "bottleneck_groups", [](const GridMap& g) { return groups_of(g); },
          "The ground truth: one int array of state ids per doorway.")
      .def("to_text", &GridMap::to_text)
      .def_property_readonly(
          "motion", [](const GridMap& g) { return g.motion() == Motion::heading ? "heading" : "compass"; },
          "'compass' (GridEnv: up, down, left, right) or 'heading' (HeadingEnv: turns and forward moves).")
      .def("with_heading_motion", &GridMap::with_heading_motion,
           "The same rooms under heading motion, named 'heading:' + name.")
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

/// The rewards, slip and start mode every env takes.
GridWorldConfig env_config(double slip, double step_reward, double goal_reward, double wall_reward,
                           const std::string& start) {
  GridWorldConfig c;
  c.slip = slip;
  c.step_reward = step_reward;
  c.goal_reward = goal_reward;
  c.wall_reward = wall_reward;
  c.start = start_mode(start);
  c.validate();
  return c;
}

/// The constructor and the Gymnasium-style API both envs share.
template <class Env, class Make>
void def_env_api(py::class_<Env>& cls, Make make) {
  cls.def(py::init([make](const py::object& map, double slip, double step_reward, double goal_reward,
                          double wall_reward, const std::string& start, int max_episode_steps) {
            return make(to_map(map), env_config(slip, step_reward, goal_reward, wall_reward, start), max_episode_steps);
          }),
          py::arg("map"), py::arg("slip") = GridWorldConfig{}.slip,
          py::arg("step_reward") = GridWorldConfig{}.step_reward,
          py::arg("goal_reward") = GridWorldConfig{}.goal_reward,
          py::arg("wall_reward") = GridWorldConfig{}.wall_reward, py::arg("start") = "map",
          py::arg("max_episode_steps") = -1)
      .def("reset", &Env::reset, py::kw_only(), py::arg("seed") = py::none(), py::arg("options") = py::none())
      .def("step", &Env::step, py::arg("action"))
      .def(
          "use_rng",
          [](Env& e, const py::object& rng) {
            if (!py::isinstance<Rng>(rng)) throw py::type_error("use_rng: expected a subgoal.Rng");
            e.use_rng(rng);
          },
          py::arg("rng"),
          "Draw from this subgoal.Rng (shared, e.g. with an OptionsWrapper and a learner) instead of the env's own; "
          "reset(seed=) then reseeds it.")
      .def_property_readonly("num_states", [](const Env& e) { return e.world().num_states(); })
      .def_property_readonly("num_actions", [](const Env& e) { return e.world().num_actions(); })
      .def_property_readonly("max_episode_steps", &Env::max_steps)
      .def_property_readonly("state", &Env::state, "The current state id.")
      .def_property_readonly(
          "grid_map", [](const Env& e) { return e.world().map(); }, "The env's GridMap.")
      .def_property_readonly("slip", [](const Env& e) { return e.world().config().slip; })
      .def(
          "outcomes",
          [](const Env& e, long long s, long long a) {
            py::list out;
            for (const Outcome& o : e.world().outcomes(checked_state(s, e.world().num_states(), "state"),
                                                       checked_action(a, e.world().num_actions(), "action")))
              out.append(py::make_tuple(o.probability, o.next_state, o.reward, o.terminated));
            return out;
          },
          py::arg("state"), py::arg("action"),
          "Gymnasium's P[s][a]: a list of (probability, next_state, reward, terminated).");
}

/// A free cell's state id, or ValueError.
StateId cell_state(const GridMap& map, int row, int col) {
  const auto s = map.state_at({row, col});
  if (!s) throw py::value_error(fmt::format("cell ({}, {}) is a wall or outside the map", row, col));
  return *s;
}

/// `subgoal.GridEnv`: the library's grid world, stepped from Python.
void bind_grid_env(py::module_& m) {
  py::class_<GridEnv> cls(m, "GridEnv",
                          R"doc(A grid world with Gymnasium's API: reset(seed=None, options=None) -> (obs, info),
step(action) -> (obs, reward, terminated, truncated, info). Observations are state ids.

GridEnv(map, slip=0.33, step_reward=-1, goal_reward=10, wall_reward=-10, start='map',
        max_episode_steps=-1)
map: a GridMap, a built-in name ('four-rooms') or map text. start: 'map' or 'random-corner'.
max_episode_steps: the time limit that sets truncated (Gymnasium's TimeLimit); -1 = the map's
cap (100 when it has none, as `subgoal detect`), 0 = none. An env never seeded uses seed 0.
A map with heading motion ('heading:four-rooms') is a HeadingEnv's, and refused here.)doc");
  def_env_api(cls, [](std::shared_ptr<const GridMap> map, GridWorldConfig c, int max_steps) {
    if (map->motion() == Motion::heading)
      throw ConfigError("map", fmt::format("'{}' has heading motion: step it with subgoal.HeadingEnv", map->name()));
    return GridEnv(std::move(map), c, max_steps);
  });
  cls.def(
         "state_to_cell",
         [](const GridEnv& e, long long s) {
           const Cell c = e.world().map().cell(checked_state(s, e.world().num_states(), "state"));
           return py::make_tuple(c.row, c.col);
         },
         py::arg("state"))
      .def(
          "cell_to_state", [](const GridEnv& e, int row, int col) { return cell_state(e.world().map(), row, col); },
          py::arg("row"), py::arg("col"))
      .def(
          "ground_truth", [](const GridEnv& e) { return groups_of(e.world().map()); },
          "The map's bottleneck groups: one int array of state ids per doorway.");
}

/// `subgoal.HeadingEnv`: MiniGrid-style rooms, stepped from Python.
void bind_heading_env(py::module_& m) {
  py::class_<HeadingEnv> cls(m, "HeadingEnv",
                             R"doc(MiniGrid-style rooms with Gymnasium's API (docs/heading-rooms.md): the state is
(cell, heading), id = 4 * cell + heading (0 up, 1 right, 2 down, 3 left); actions 0 turn left,
1 turn right, 2 forward. Forward moves as a GridEnv's move in the heading's direction; a turn costs
step_reward and stays in the cell; a slip replaces the action by a uniformly random one of the
three. reset draws the start cell as a GridEnv does, then the heading uniformly.

HeadingEnv(map, slip=0.33, step_reward=-1, goal_reward=10, wall_reward=-10, start='map',
           max_episode_steps=-1)
map: as GridEnv's ('four-rooms', 'heading:rooms-v1:seed=3', a GridMap, map text); a compass map
is taken under heading motion. max_episode_steps -1 = twice the map's cap.)doc");
  def_env_api(cls, [](std::shared_ptr<const GridMap> map, GridWorldConfig c, int max_steps) {
    if (map->motion() == Motion::compass) map = std::make_shared<const GridMap>(map->with_heading_motion());
    return HeadingEnv(std::move(map), c, max_steps);
  });
  cls.def(
         "state_to_cell",
         [](const HeadingEnv& e, long long s) {
           const StateId id = checked_state(s, e.world().num_states(), "state");
           const Cell c = e.world().map().cell(HeadingWorld::cell_of(id));
           return py::make_tuple(c.row, c.col);
         },
         py::arg("state"), "The (row, col) of a state's cell.")
      .def(
          "heading_of",
          [](const HeadingEnv& e, long long s) {
            return static_cast<int>(HeadingWorld::heading_of(checked_state(s, e.world().num_states(), "state")));
          },
          py::arg("state"), "A state's heading: 0 up, 1 right, 2 down, 3 left.")
      .def(
          "cell_to_state",
          [](const HeadingEnv& e, int row, int col, int heading) {
            if (heading < 0 || heading > 3)
              throw py::value_error(
                  fmt::format("heading: {} is outside [0, 3] (0 up, 1 right, 2 down, 3 left)", heading));
            return HeadingWorld::state_of(cell_state(e.world().map(), row, col), static_cast<Heading>(heading));
          },
          py::arg("row"), py::arg("col"), py::arg("heading"))
      .def(
          "ground_truth", [](const HeadingEnv& e) { return groups_of(e.world().doorway_states()); },
          "The doorways: one int array per doorway, its cells under every heading.")
      .def(
          "edges",
          [](const HeadingEnv& e, const std::string& neighbourhood) {
            CompactGraph moves;
            const CompactGraph* graph = e.world().neighbourhood().get();
            if (neighbourhood == "moves") {
              moves = heading_move_graph(e.world());
              graph = &moves;
            } else if (neighbourhood != "cells") {
              throw py::value_error(fmt::format(
                  "neighbourhood: '{}' is not 'cells' (the 3x3 cells under every heading) or 'moves'", neighbourhood));
            }
            return edge_array(*graph);
          },
          py::arg("neighbourhood") = "cells",
          R"doc(The neighbourhood graph for Source(num_states=, num_actions=, edges=) as an (E, 2) int array.
'cells' (the library's choice, as Source(map=) and compare use): states whose cells are the same or
king-move neighbours, whatever the headings. 'moves': each state and the three states its actions
reach. docs/heading-rooms.md compares them.)doc");
}

}  // namespace

void bind_envs(py::module_& m) {
  bind_maps(m);
  bind_grid_env(m);
  bind_heading_env(m);
}

}  // namespace subgoal::python
