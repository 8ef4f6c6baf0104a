"""Experience protocols from Python: a log recorded under a protocol, replayed through the sources,
gives them exactly what `subgoal detect --experience` gives them; bad names and parameters raise."""
import json
import subprocess

import numpy as np
import pytest

import subgoal

PROTOCOLS = [("task", None), ("random-walk", None), ("random-starts", None),
             ("multi-goal", {"period": 3, "goals": 4}), ("explorer", {"bonus": 2.5})]


@pytest.mark.parametrize("name,params", PROTOCOLS)
def test_replayed_protocol_log_equals_the_cli_run(name, params, cli):
    sources = ["free-energy", "visit-frequency", "betweenness"]
    args = [cli, "detect", "--env", "four-rooms", "--episodes", "8", "--seed", "6", "--source", ",".join(sources),
            "--format", "json", "--states", "json", "--no-progress", "--experience", name]
    for key, value in (params or {}).items():
        args += ["--experience-param", f"{key}={value}"]
    live = json.loads(subprocess.run(args, check=True, capture_output=True, text=True).stdout)
    log = subgoal.record_sarsa_experience("four-rooms", episodes=8, seed=6, experience=name,
                                          experience_params=params)
    grid = subgoal.GridMap.builtin("four-rooms")
    for source in sources:
        py = subgoal.Source(source, "four-rooms", seed=6)
        py.observe_batch(**log)
        entry = live["runs"][0]["sources"][source]
        assert np.array(entry["scores"], dtype=np.float64).tobytes() == py.scores().tobytes(), source
        assert [tuple(c) for c in entry["subgoals"]] == [grid.cell(int(s)) for s in py.subgoals()], source


def test_protocols_change_the_experience():
    logs = {name: subgoal.record_sarsa_experience("four-rooms", episodes=10, seed=2, experience=name,
                                                  experience_params=params) for name, params in PROTOCOLS}
    firsts = {name: log["state"][np.r_[0, np.flatnonzero(np.diff(log["episode"])) + 1]]
              for name, log in logs.items()}
    assert len(set(firsts["task"])) == 1  # the map's start
    assert len(set(firsts["random-starts"])) > 5
    goal = subgoal.GridMap.builtin("four-rooms").goal
    ends = {name: set(log["next_state"][log["terminated"].astype(bool)]) for name, log in logs.items()}
    assert ends["task"] <= {goal}
    assert len(ends["multi-goal"]) >= 2  # several goals ended episodes
    assert not np.array_equal(logs["random-walk"]["action"][:50], logs["task"]["action"][:50])


def test_bad_protocols_raise_value_errors_naming_the_parameter():
    with pytest.raises(ValueError, match="experience: unknown protocol 'nope'"):
        subgoal.record_sarsa_experience("two-rooms", experience="nope")
    with pytest.raises(ValueError, match="experience.period"):
        subgoal.record_sarsa_experience("two-rooms", experience="multi-goal", experience_params={"period": 0})
    with pytest.raises(ValueError, match="experience.bonus"):
        subgoal.record_sarsa_experience("two-rooms", experience="task", experience_params={"bonus": 1})
    with pytest.raises(ValueError, match="transitions"):
        subgoal.record_sarsa_experience("two-rooms", experience="logged")
    with pytest.raises(TypeError):
        subgoal.record_sarsa_experience("two-rooms", experience="explorer", experience_params={"bonus": [1]})


def test_held_out_protocol_tables_at_reduced_size(cli, tmp_path):
    """docs/scripts/held_out.py protocols --quick: one table per protocol, and the robustness table
    holds each source's worst F1@1 over them (the page's tables come from the full-size run)."""
    import os
    import pathlib
    import sys
    script = pathlib.Path(__file__).resolve().parents[2] / "docs" / "scripts" / "held_out.py"
    out = subprocess.run([sys.executable, str(script), "protocols", cli, str(tmp_path), "--quick"], check=True,
                         capture_output=True, text=True).stdout
    sections = out.split("\n**")
    protocols = [s.split("**")[0] for s in sections[1:6]]
    assert protocols == ["task", "random-walk", "random-starts", "multi-goal", "explorer"]
    f1 = {}  # (protocol, p, source) -> mean F1@1
    for protocol, section in zip(protocols, sections[1:6]):
        for line in section.splitlines():
            cells = [c.strip() for c in line.split("|")[1:-1]]
            if len(cells) == 8 and cells[1].startswith("`"):
                f1[protocol, cells[0], cells[1]] = float(cells[4].split()[0])
    assert len(f1) == 5 * 3 * 3
    robust = [l for l in sections[6].splitlines() if l.startswith("| 0")]
    assert len(robust) == 9
    for line in robust:
        p, source, worst, under = [c.strip() for c in line.split("|")[1:-1]]
        values = {q: f1[q, p, source] for q in protocols}
        assert float(worst.split()[0]) == min(values.values())
        assert values[under] == min(values.values())
    assert os.path.exists(tmp_path / "multi-goal" / "p0.33" / "results.json")
