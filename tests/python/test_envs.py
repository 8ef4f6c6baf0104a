"""The Gymnasium-style envs: signatures, seeding, geometry, ground truth, model."""
import numpy as np
import pytest

import subgoal


def test_reset_and_step_follow_gymnasium_signatures():
    env = subgoal.make("four-rooms", slip=0.0)
    obs, info = env.reset(seed=3)
    assert obs == env.grid_map.start and isinstance(info, dict)
    out = env.step(1)
    assert len(out) == 5
    obs2, reward, terminated, truncated, info = out
    assert isinstance(obs2, int) and isinstance(reward, float)
    assert terminated is False and truncated is False
    assert info["cell"] == env.state_to_cell(obs2)
    assert env.observation_space.n == env.num_states == env.grid_map.num_states
    assert env.action_space.n == env.num_actions == 4


def test_same_seed_same_trajectory():
    def trajectory(seed):
        env = subgoal.make("two-rooms", slip=0.5)
        env.reset(seed=seed)
        return [env.step(a % 4)[0] for a in range(60)]

    assert trajectory(5) == trajectory(5)
    assert trajectory(5) != trajectory(6)


def test_time_limit_sets_truncated():
    env = subgoal.make("two-rooms", max_episode_steps=3)
    env.reset(seed=0)
    flags = [env.step(0)[3] for _ in range(3)]
    assert flags == [False, False, True]
    with pytest.raises(subgoal.Error, match="reset"):
        env.step(0)


def test_state_cell_round_trip_and_ground_truth():
    env = subgoal.make("four-rooms-v1")
    coords = env.grid_map.coords()
    assert coords.shape == (env.num_states, 2)
    for s in range(env.num_states):
        assert env.cell_to_state(*env.state_to_cell(s)) == s
        assert tuple(coords[s]) == env.state_to_cell(s)
    groups = env.ground_truth()
    assert len(groups) == 4 and all(g.dtype.kind == "i" for g in groups)
    with pytest.raises(ValueError, match="wall"):
        env.cell_to_state(0, 0)


def test_outcomes_are_a_distribution():
    env = subgoal.make("two-rooms", slip=0.33)
    for s in range(0, env.num_states, 7):
        for a in range(env.num_actions):
            assert sum(p for p, *_ in env.outcomes(s, a)) == pytest.approx(1.0)


def test_map_text_and_bad_input():
    env = subgoal.GridEnv("#####\n#S.G#\n#####\n", slip=0.0)
    env.reset()
    assert env.step(3)[0] == 1
    assert env.step(3)[1:3] == (10.0, True)
    with pytest.raises(ValueError, match=":2:4: unknown map character"):
        subgoal.GridMap.parse("#####\n#S.Q#\n#####\n")
    with pytest.raises(ValueError, match="env"):
        subgoal.make("five-rooms")
    with pytest.raises(ValueError, match="slip"):
        subgoal.make("two-rooms", slip=1.5)
    env.reset()
    with pytest.raises(IndexError, match="action 4"):
        env.step(4)
    with pytest.raises(TypeError):
        env.step("up")
    with pytest.raises(TypeError):
        env.reset(3)  # seed is keyword-only, as in Gymnasium


def test_generated_rooms_by_name_and_seed():
    # The rooms-v1 family (docs/held-out.md) is addressed by name and seed like a built-in room.
    a, b = subgoal.make("rooms-v1:seed=17"), subgoal.make("rooms-v1:seed=17")
    assert a.grid_map.to_text() == b.grid_map.to_text()
    assert a.grid_map.to_text() != subgoal.make("rooms-v1:seed=18").grid_map.to_text()
    assert len(a.ground_truth()) >= 1
    with pytest.raises(ValueError):
        subgoal.make("rooms-v1:seed=x")
