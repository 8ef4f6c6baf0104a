"""The usage modes from Python: room options, task-independent planning, the learner's use and
interrupt settings (the same Q tables as the library's C++ loop) and the wrapper's interrupt hook."""
import pytest

import subgoal


def four_rooms_options(initiation="room", **plan):
    env = subgoal.make("four-rooms", slip=0.0)
    graph = subgoal.TransitionGraph.from_model(env)
    options, info = subgoal.build_options(subgoal.oracle_subgoals(env), graph, env.grid_map.goal, env.num_actions,
                                          initiation=initiation)
    subgoal.plan_option_policies(env, options, **plan)
    return env, options, info


def test_room_initiation_gives_two_options_per_room():
    _, options, info = four_rooms_options()
    assert options.num_extended == 8 and len(info["built"]) == 4
    rooms = {options[k].name.split("-to-")[0] for k in range(4, len(options))}
    assert len(rooms) == 4


FOUR_ROOMS_GOAL_9_9 = """name four-rooms-goal-9-9
#############
#S....#.....#
#.....#.....#
#.....D.....#
#.....#.....#
#.....#.....#
##D####.....#
#.....###D###
#.....#.....#
#.....#..G..#
#.....D.....#
#.....#.....#
#############
"""


def test_task_independent_planning_is_the_default_and_ignores_the_goal():
    # The goal (9,9) lies on the way from the lower-right room to the east hallway (7,9).
    env = subgoal.GridEnv(subgoal.GridMap.parse(FOUR_ROOMS_GOAL_9_9), slip=0.0)
    graph = subgoal.TransitionGraph.from_model(env)
    built = [subgoal.build_options(subgoal.oracle_subgoals(env), graph, env.grid_map.goal, 4)[0] for _ in range(3)]
    subgoal.plan_option_policies(env, built[0])
    subgoal.plan_option_policies(env, built[1], task_independent=True)
    subgoal.plan_option_policies(env, built[2], task_independent=False)
    assert built[0] == built[1]
    assert built[0] != built[2]
    below = env.grid_map.state_at(10, 9)
    east = next(k for k in range(4, len(built[0])) if env.state_to_cell(built[0][k].subgoal) == (7, 9))
    assert list(built[0][east].greedy_actions(below)) == [0]  # up, through the goal
    assert 0 not in list(built[2][east].greedy_actions(below))  # around it


def test_learner_use_and_interrupt_reach_the_cxx_learner():
    env, options, _ = four_rooms_options()
    learner = subgoal.OptionLearner(options, kind="intra-option-q", learn_option_policies=False, use="options-only")
    hallway_room_cell = 0  # (1,1): options of its room start there, so the primitives are not offered
    assert all(k >= 4 for k in learner.available(hallway_room_cell))
    interrupting = subgoal.OptionLearner(options, kind="intra-option-q", learn_option_policies=False, interrupt=True)
    with pytest.raises(RuntimeError, match="interrupts options"):
        interrupting.choose_option(0, subgoal.Rng(1))
    with pytest.raises(ValueError, match="option-use"):
        subgoal.OptionLearner(options, use="sometimes")


def test_the_wrapper_interrupt_hook_stops_an_option_where_it_says():
    env, options, _ = four_rooms_options()
    calls = []

    def stop_after_two(state, action):
        calls.append((state, action))
        return len(calls) >= 2

    wrapper = subgoal.OptionsWrapper(env, options, interrupt=stop_after_two)
    s, _ = wrapper.reset(seed=1)
    k = next(k for k in range(4, len(options)) if wrapper.action_mask(s)[k])
    _, _, terminated, _, info = wrapper.step(k)
    assert not terminated and info["ended_by"] == "interrupted" and info["duration"] == 2
    assert calls[0][1] == k
    learner = subgoal.OptionLearner(options, kind="smdp-q", learn_option_policies=False)
    rng = subgoal.Rng(1)
    learner.begin_episode(int(s))
    learner.choose_option(int(s), rng)
    learner.learn_option(info["steps"], "interrupted", 0, rng, False, False)  # accepted as an ending
