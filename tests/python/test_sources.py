"""Sources fed from Python: step by step, batch, the C++ CLI, and bad input."""
import json
import subprocess

import numpy as np
import pytest

import subgoal

COLUMNS = subgoal.TRANSITION_COLUMNS


def step_by_step(source, log, with_next_action=True):
    e = log["episode"]
    for i in range(len(e)):
        if i == 0 or e[i] != e[i - 1]:
            if i > 0:
                source.end_episode()
            source.begin_episode(log["state"][i])
        source.observe(log["state"][i], log["action"][i], log["reward"][i], log["next_state"][i],
                       log["terminated"][i], log["truncated"][i],
                       next_action=log["next_action"][i] if with_next_action else None)
    source.end_episode()


@pytest.fixture(scope="module")
def log():
    return subgoal.record_sarsa_experience("two-rooms", episodes=12, seed=4)


def test_every_registered_source_runs_step_by_step_and_batch(log):
    names = [n for n, _ in subgoal.registered_sources()]
    assert "free-energy" in names and "betweenness" in names
    for name in names:
        a = subgoal.Source(name, "two-rooms", seed=4)
        b = subgoal.Source(name, "two-rooms", seed=4)
        a.observe_batch(**log)
        step_by_step(b, log)
        assert a.scores().dtype == np.float64 and a.scores().shape == (a.num_states,)
        assert np.all(np.isfinite(a.scores()))
        assert a.scores().tobytes() == b.scores().tobytes(), name
        assert np.array_equal(a.subgoals(), b.subgoals()), name
        assert len(a.history()) == a.episodes == 12


def test_differential_against_the_cli(log, cli, tmp_path):
    sources = ["free-energy", "visit-frequency", "betweenness"]
    live = json.loads(subprocess.run(
        [cli, "detect", "--env", "two-rooms", "--episodes", "12", "--seed", "4", "--source", ",".join(sources),
         "--format", "json", "--states", "json", "--no-progress"], check=True, capture_output=True, text=True).stdout)
    path = tmp_path / "log.csv"
    subgoal.save_transitions(str(path), **log)
    replayed = json.loads(subprocess.run(
        [cli, "detect", "--env", "two-rooms", "--transitions", str(path), "--seed", "4", "--source",
         ",".join(sources), "--format", "json", "--states", "json", "--no-progress"], check=True, capture_output=True, text=True).stdout)
    grid = subgoal.GridMap.builtin("two-rooms")
    for name in sources:
        py = subgoal.Source(name, "two-rooms", seed=4)
        py.observe_batch(**log)
        for doc in (live, replayed):
            entry = doc["runs"][0]["sources"][name]
            assert np.array(entry["scores"], dtype=np.float64).tobytes() == py.scores().tobytes(), name
            cells = [grid.cell(int(s)) for s in py.subgoals()]
            assert [tuple(c) for c in entry["subgoals"]] == cells, name
    assert live["summary"] == replayed["summary"]


def test_free_energy_replayed_q_equals_the_logging_agent():
    # Without next_action the terminal-free end of a truncated episode bootstraps greedily, so the
    # recorded a' is what makes the replay exact; with it the replay is the agent itself.
    log = subgoal.record_sarsa_experience("four-rooms", episodes=5, seed=2)
    with_next = subgoal.Source("free-energy", "four-rooms", seed=2)
    with_next.observe_batch(**log)
    reference = subgoal.Source("free-energy", "four-rooms", seed=2)
    step_by_step(reference, log)
    assert with_next.q_table().tobytes() == reference.q_table().tobytes()
    without = subgoal.Source("free-energy", "four-rooms", seed=2)
    cols = {k: log[k] for k in COLUMNS}
    without.observe_batch(**cols)
    assert log["truncated"].any()
    assert not np.array_equal(without.q_table(), with_next.q_table())


def test_kernel_says_which_free_energy_kernel_runs(log, monkeypatch):
    assert subgoal.Source("free-energy", "two-rooms").kernel == "exact"
    assert subgoal.Source("visit-frequency", "two-rooms").kernel is None
    fast = subgoal.Source("free-energy", "two-rooms", params={"kernel": "fast"})
    assert fast.kernel == ("fast" if subgoal.fast_kernel_available() else "exact")
    # Switched off: kernel='fast' runs the exact kernel, with the exact kernel's bits.
    monkeypatch.setenv("SUBGOAL_FAST_KERNEL", "off")
    assert not subgoal.fast_kernel_available()
    off = subgoal.Source("free-energy", "two-rooms", params={"kernel": "fast"})
    assert off.kernel == "exact"
    exact = subgoal.Source("free-energy", "two-rooms")
    off.observe_batch(**log)
    exact.observe_batch(**log)
    assert off.scores().tobytes() == exact.scores().tobytes()


def test_caller_q_mode(log):
    q = np.linspace(-1, 1, 101 * 4).reshape(101, 4)
    a = subgoal.Source("free-energy", "two-rooms", q="caller")
    a.observe_batch(**log, q=q, epsilon=0.2)
    b = subgoal.Source("free-energy", "two-rooms", q="caller")
    e = log["episode"]
    for i in range(len(e)):
        if i == 0 or e[i] != e[i - 1]:
            if i > 0:
                b.end_episode()
            b.begin_episode(log["state"][i], q=q, epsilon=0.2)
        b.observe(log["state"][i], log["action"][i], log["reward"][i], log["next_state"][i], log["terminated"][i],
                  log["truncated"][i], q=q, epsilon=0.2)
    b.end_episode()
    assert a.scores().tobytes() == b.scores().tobytes()
    with pytest.raises(ValueError, match="q="):
        b.begin_episode(0)
    with pytest.raises(ValueError, match=r"shape \(101, 4\)"):
        b.begin_episode(0, q=q[:, :3])
    with pytest.raises(ValueError, match="caller"):
        subgoal.Source("free-energy", "two-rooms").begin_episode(0, q=q)


def test_csv_round_trip(log, tmp_path):
    path = tmp_path / "t.csv"
    subgoal.save_transitions(str(path), **log)
    back = subgoal.load_transitions(str(path))
    for k in log:
        assert np.array_equal(back[k], log[k]), k


def test_bad_input_raises_clear_python_exceptions(log):
    src = subgoal.Source("free-energy", "two-rooms")
    cols = {k: log[k] for k in COLUMNS}
    with pytest.raises(TypeError, match="state: expected an integer array, got dtype float64"):
        src.observe_batch(**{**cols, "state": cols["state"].astype(float)})
    with pytest.raises(ValueError, match="2-D|1-D"):
        src.observe_batch(**{**cols, "action": np.zeros((3, 2), dtype=np.int64)})
    bad = cols["next_state"].copy()
    bad[5] = 999
    with pytest.raises(ValueError, match=r"row 5, column next_state: 999 is outside \[0, 101\)"):
        src.observe_batch(**{**cols, "next_state": bad})
    nan = cols["reward"].copy()
    nan[3] = np.nan
    with pytest.raises(ValueError, match="row 3, column reward: nan is not a finite number"):
        src.observe_batch(**{**cols, "reward": nan})
    with pytest.raises(ValueError, match="has 3 entries"):
        src.observe_batch(**{**cols, "reward": cols["reward"][:3]})
    with pytest.raises(ValueError, match="not 0 or 1"):
        src.observe_batch(**{**cols, "terminated": np.full(len(cols["state"]), 2)})
    assert src.episodes == 0  # nothing was fed
    with pytest.raises(ValueError, match="source.*free-energy"):
        subgoal.Source("no-such-source", "two-rooms")
    with pytest.raises(ValueError, match="alpha"):
        subgoal.Source("free-energy", "two-rooms", params={"alpha": -1})
    with pytest.raises(ValueError, match="colour"):
        subgoal.Source("free-energy", "two-rooms", params={"colour": 1})
    with pytest.raises(ValueError, match="schedule"):
        subgoal.Source("free-energy", "two-rooms", schedule="fast")
    src.begin_episode(0)
    with pytest.raises(IndexError, match="state 500"):
        src.observe(500, 0, 0.0, 1)
    with pytest.raises(IndexError, match="action 9"):
        src.observe(0, 9, 0.0, 1)
    with pytest.raises(ValueError, match="reward"):
        src.observe(0, 0, float("nan"), 0)
    with pytest.raises(subgoal.Error, match="previous step ended"):
        src.observe(0, 0, -1.0, 1)
        src.observe(5, 0, -1.0, 1)
    with pytest.raises(subgoal.Error, match="already open"):
        src.begin_episode(0)
    src.end_episode()
    with pytest.raises(subgoal.Error, match="no episode"):
        src.end_episode()
    with pytest.raises(IndexError):
        src.begin_episode(-1)


def test_a_missing_or_misnamed_column_is_named_in_one_line(tmp_path):
    source = subgoal.Source("free-energy", "two-rooms")
    ids = np.zeros(3, np.int64)
    with pytest.raises(ValueError, match=r"^observe_batch: the column 'reward' is missing \(the columns: episode, "):
        source.observe_batch(episode=ids, state=ids, action=ids, next_state=ids, terminated=ids, truncated=ids)
    with pytest.raises(ValueError, match=r"^observe_batch: 'rewards' is not a column \(the columns: "):
        source.observe_batch(ids, ids, ids, rewards=np.zeros(3), next_state=ids, terminated=ids, truncated=ids)
    with pytest.raises(ValueError, match=r"^save_transitions: the column 'truncated' is missing"):
        subgoal.save_transitions(str(tmp_path / "log.csv"), ids, ids, ids, np.zeros(3), ids, ids)
    assert source.episodes == 0 and not (tmp_path / "log.csv").exists()  # refused before any work
