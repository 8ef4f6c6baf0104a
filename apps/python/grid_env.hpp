#pragma once
// The Python envs (declared here so the options bindings can plan on the grid env's model).
#include <type_traits>

#include "bind_common.hpp"
#include "subgoal/error.hpp"
#include "subgoal/experiment.hpp"
#include "subgoal/grid_world.hpp"
#include "subgoal/heading_world.hpp"

namespace subgoal::python {

/// A world (GridWorld or HeadingWorld) with the state Gymnasium keeps inside an env: the current
/// state, the generator and the step count of the time limit (Gymnasium's TimeLimit wrapper, here
/// a constructor argument).
template <class World>
class TabularEnv {
 public:
  TabularEnv(std::shared_ptr<const GridMap> map, GridWorldConfig config, int max_episode_steps)
      : world_(std::move(map), config), max_steps_(max_episode_steps) {
    if (max_steps_ < 0) max_steps_ = default_episode_cap(world_.map());
  }

  inline py::tuple reset(const py::object& seed, const py::object& /*options*/) {
    if (!seed.is_none()) {
      const long long value = seed.cast<long long>();
      if (value < 0) throw py::value_error("seed: must be >= 0");
      rng().reseed(static_cast<std::uint64_t>(value));
    }
    state_ = world_.reset(rng());
    steps_ = 0;
    started_ = true;
    return py::make_tuple(state_, info(state_));
  }

  py::tuple step(long long action) {
    if (!started_) throw Error("step: call reset() first");
    const ActionId a = checked_action(action, world_.num_actions(), "action");
    const StepResult r = world_.step(state_, a, rng());
    state_ = r.next_state;
    ++steps_;
    const bool truncated = !r.terminated && max_steps_ > 0 && steps_ >= max_steps_;
    if (r.terminated || truncated) started_ = false;
    return py::make_tuple(state_, r.reward, r.terminated, truncated, info(state_));
  }

  py::dict info(StateId s) const {
    py::dict d;
    if constexpr (std::is_same_v<World, HeadingWorld>) {
      const Cell c = world_.map().cell(HeadingWorld::cell_of(s));
      d["cell"] = py::make_tuple(c.row, c.col);
      d["heading"] = static_cast<int>(HeadingWorld::heading_of(s));
    } else {
      const Cell c = world_.map().cell(s);
      d["cell"] = py::make_tuple(c.row, c.col);
    }
    return d;
  }

  /// Draw from `rng` (a Python subgoal.Rng, kept alive here) instead of the env's own generator,
  /// e.g. one generator shared with an OptionsWrapper and a learner.
  void use_rng(const py::object& rng) {
    owner_ = rng;
    shared_ = &rng.cast<Rng&>();
  }
  Rng& rng() { return shared_ ? *shared_ : rng_; }

  const World& world() const { return world_; }
  int max_steps() const { return max_steps_; }
  StateId state() const { return state_; }

 private:
  World world_;
  Rng rng_{0};
  py::object owner_;       // keeps a shared generator alive
  Rng* shared_ = nullptr;  // the shared generator, when use_rng was called
  StateId state_ = 0;
  int steps_ = 0;
  int max_steps_;
  bool started_ = false;
};

using GridEnv = TabularEnv<GridWorld>;
using HeadingEnv = TabularEnv<HeadingWorld>;

}  // namespace subgoal::python
