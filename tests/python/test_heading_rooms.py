"""Heading rooms from Python (docs/heading-rooms.md): HeadingEnv's moves by hand on a tiny map,
its helpers and errors, sources on (cell, heading) states, and the neighbourhood script."""
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import subgoal

ROOT = pathlib.Path(__file__).resolve().parents[2]
# Cells: 0 = (1,1) start, 1 = (1,2), 2 = (1,3) goal, 3 = (2,2).
TINY = "name tiny\n#####\n#S.G#\n##.##\n#####\n"
UP, RIGHT, DOWN, LEFT = range(4)
TURN_LEFT, TURN_RIGHT, FORWARD = range(3)


def test_moves_by_hand():
    env = subgoal.HeadingEnv(TINY, slip=0.0)
    assert (env.num_states, env.num_actions) == (16, 3)
    assert env.max_episode_steps == 200  # twice the map's default cap of 100
    s, info = env.reset(seed=4)
    assert info["cell"] == (1, 1) and s == env.cell_to_state(1, 1, info["heading"])
    # Face right whatever the start heading, then move: (1,1) -> (1,2) -> the goal.
    while env.heading_of(env.state) != RIGHT:
        s, r, terminated, truncated, info = env.step(TURN_RIGHT)
        assert (r, terminated, info["cell"]) == (-1.0, False, (1, 1))
    s, r, terminated, _, info = env.step(FORWARD)
    assert (info["cell"], info["heading"], r, terminated) == ((1, 2), RIGHT, -1.0, False)
    s, r, terminated, _, info = env.step(TURN_LEFT)
    assert info["heading"] == UP
    s, r, terminated, _, info = env.step(FORWARD)  # the wall above
    assert (info["cell"], r, terminated) == ((1, 2), -10.0, False)
    env.step(TURN_RIGHT)
    s, r, terminated, _, info = env.step(FORWARD)
    assert (info["cell"], r, terminated) == ((1, 3), 10.0, True)
    assert env.outcomes(env.cell_to_state(1, 2, RIGHT), FORWARD) == [(1.0, env.cell_to_state(1, 3, RIGHT), 10.0, True)]


def test_helpers_names_and_errors():
    env = subgoal.make("heading:four-rooms")
    assert isinstance(env, subgoal.HeadingEnv) and env.grid_map.motion == "heading"
    assert env.grid_map.name == "heading:four-rooms-v1"
    assert env.observation_space.n == 4 * env.grid_map.num_states and env.action_space.n == 3
    assert subgoal.HeadingEnv(subgoal.GridMap.builtin("four-rooms")).num_states == env.num_states
    for s in (0, 5, 17, env.num_states - 1):
        row, col = env.state_to_cell(s)
        assert env.cell_to_state(row, col, env.heading_of(s)) == s
    with pytest.raises(ValueError, match="heading: 4 is outside"):
        env.cell_to_state(1, 1, 4)
    with pytest.raises(ValueError, match="wall or outside"):
        env.cell_to_state(0, 0, 0)
    with pytest.raises(ValueError, match="neighbourhood: 'hops'"):
        env.edges("hops")
    with pytest.raises(ValueError, match="step it with subgoal.HeadingEnv"):
        subgoal.GridEnv("heading:four-rooms")
    with pytest.raises(ValueError, match="has heading motion"):
        subgoal.record_sarsa_experience("heading:two-rooms", episodes=1)
    doors = env.ground_truth()
    assert len(doors) == 4 and all(len(d) == 4 for d in doors)  # one cell under every heading
    assert {env.state_to_cell(int(s)) for s in doors[0]} == {env.state_to_cell(int(doors[0][0]))}


def test_neighbourhoods():
    env = subgoal.HeadingEnv("four-rooms")
    cells, moves = env.edges(), env.edges("moves")
    assert cells.shape[1] == 2 and moves.shape[1] == 2
    assert np.all(cells[:, 0] < cells[:, 1])
    # 'cells' is the graph Source(map=env) uses: the same edges.
    assert np.array_equal(subgoal.Source("betweenness", map=env).edges, cells)
    # In 'moves' every state touches its two turns, so every state has degree >= 2.
    degree = np.bincount(moves.ravel(), minlength=env.num_states)
    assert degree.min() >= 2


def test_sources_on_heading_states():
    oracle = subgoal.Source("oracle", map="heading:four-rooms")
    env = subgoal.HeadingEnv("four-rooms")
    assert oracle.num_states == env.num_states and oracle.num_actions == 3
    door_cells = {env.state_to_cell(int(g[0])) for g in env.ground_truth()}
    oracle.begin_episode(0)
    oracle.end_episode()  # subgoals are computed at the end of an episode
    assert {env.state_to_cell(int(s)) for s in oracle.subgoals()} == door_cells
    # A plain Source fed by run_episode on a HeadingEnv (the library's loop, any learner).
    learner = subgoal.OptionLearner(subgoal.OptionSet(env.num_states, env.num_actions), kind="intra-option-q")
    source = subgoal.Source("betweenness", map=env)
    rng = subgoal.Rng(1)
    env.reset(seed=1)
    for _ in range(30):
        subgoal.run_episode(env, learner, rng, observers=[source])
    assert len(source.subgoals()) >= 1
    assert all(0 <= s < env.num_states for s in source.subgoals())


def test_neighbourhood_script_quick():
    run = subprocess.run([sys.executable, str(ROOT / "docs" / "scripts" / "heading_rooms.py"), "neighbourhoods",
                          "--quick"], env=dict(os.environ), capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    rows = [line for line in run.stdout.splitlines() if line.startswith("| `")]
    assert len(rows) == 6
    betweenness_cells = next(r for r in rows if r.startswith("| `betweenness` | cells"))
    assert float(betweenness_cells.split("|")[3].split()[0]) >= 0.5
