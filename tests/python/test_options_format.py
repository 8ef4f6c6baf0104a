"""The self-contained options file (docs/options-format.md): every writer's output against the JSON
Schema (docs/options.schema.json), broken files rejected by the schema and by the C++ loader, and
the exported options run in an independent small grid written from the file alone."""
import copy
import json
import os
import subprocess

import jsonschema
import numpy as np
import pytest

import subgoal

SCHEMA_PATH = os.path.join(os.path.dirname(__file__), "..", "..", "docs", "options.schema.json")


@pytest.fixture(scope="module")
def validator():
    with open(SCHEMA_PATH) as f:
        schema = json.load(f)
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


@pytest.fixture(scope="module")
def four_rooms_export(cli, tmp_path_factory):
    """`subgoal options` on four-rooms (learned policies, the default) with a detected and the
    ground-truth source: the option files and the summary with the reach rates it reports."""
    out = str(tmp_path_factory.mktemp("options") / "four-rooms")
    subprocess.run([cli, "options", "--env", "four-rooms", "--source", "free-energy,ground-truth", "--episodes", "50",
                    "--seed", "1", "--figure-format", "svg", "--out", out], check=True, capture_output=True)
    with open(os.path.join(out, "options.json")) as f:
        summary = json.load(f)
    return out, summary


# --- an independent grid, written from the exported file alone ---------------------------------

class FileGrid:
    """The grid of an options file: free cells, start, goal, teleports and transfers read from the
    map text; state ids from the file's table; moves from its action encoding."""

    def __init__(self, doc):
        rows, self.teleport, self.transfer = [], {}, {}
        for line in doc["map"]["text"].split("\n"):
            if not line or line.startswith(";"):
                continue
            if line[0].islower():  # a directive
                words = line.replace("->", " ").split()
                if words[0] in ("teleport", "transfer"):
                    r, c, r2, c2 = map(int, words[1:5])
                    getattr(self, words[0])[(r, c)] = (r2, c2)
                continue
            rows.append(line)
        self.free = {(r, c) for r, row in enumerate(rows) for c, ch in enumerate(row) if ch != "#"}
        self.goal = next((r, c) for r, row in enumerate(rows) for c, ch in enumerate(row) if ch == "G")
        self.cells = [tuple(cell) for cell in doc["states"]]
        assert sorted(self.cells) == sorted(self.free), "the state table lists the free cells"
        self.state = {cell: s for s, cell in enumerate(self.cells)}
        self.actions = doc["actions"]

    def outcomes(self, s, a, slip):
        """[(probability, next_state, terminated)] of action a in s: a slip (probability `slip`)
        replaces the action by one of the four moves, uniformly."""
        result = [(1.0 - slip, a)] + [(slip / 4.0, m) for m in range(4)]
        return [(p, *self.move(s, m)) for p, m in result if p > 0.0]

    def move(self, s, a):
        r, c = self.cells[s]
        if self.actions[a]["move"] is None:  # transfer
            nxt = self.transfer.get((r, c), (r, c))
        else:
            dr, dc = self.actions[a]["move"]
            nxt = (r + dr, c + dc)
            if nxt not in self.free:
                nxt = (r, c)  # a wall bump leaves the agent in place
            nxt = self.teleport.get(nxt, nxt)
        return self.state[nxt], nxt == self.goal


def reach_rate(grid, option, slip):
    """The share of starts in the initiation set (the subgoal excluded) that end at the subgoal
    before leaving the initiation set, meeting certain termination or ending the task: exact,
    by iterating the absorbing chain of the option's policy (uniform over its listed actions)."""
    goal, init = option["subgoal"]["state"], set(option["initiation"])
    beta, policy = option["termination"], {row["state"]: row["actions"] for row in option["policy"]}
    # No option starts at the task's goal (the episode has ended there), though a task-independent
    # option may hold it in its initiation set.
    starts = [s for s in option["initiation"] if s != goal and grid.cells[s] != grid.goal]
    chains = {s: [(1.0 / len(policy[s]) * p, nxt, done) for a in policy[s] for p, nxt, done in grid.outcomes(s, a, slip)]
              for s in starts}
    reach = {s: 0.0 for s in init}
    for _ in range(100000):
        change = 0.0
        for s in starts:
            total = sum(p * (1.0 if nxt == goal else reach[nxt] if not done and nxt in init and beta[nxt] < 1.0 else 0.0)
                        for p, nxt, done in chains[s])
            change, reach[s] = max(change, abs(total - reach[s])), total
        if change < 1e-13:
            break
    return sum(reach[s] for s in starts) / len(starts) if starts else 1.0


def test_independent_grid_reproduces_the_reported_reach_rates(four_rooms_export):
    out, summary = four_rooms_export
    checked = 0
    for source in summary["sources"]:
        with open(os.path.join(out, source["file"])) as f:
            doc = json.load(f)
        grid = FileGrid(doc)
        assert doc["source"]["name"] == source["source"] and doc["slip"] == 0.33
        assert [o["name"] for o in doc["options"]] == [o["name"] for o in source["options"]]
        for option, reported in zip(doc["options"], source["options"]):
            rate0 = reach_rate(grid, option, 0.0)
            assert rate0 == pytest.approx(reported["reach_rate_slip0"], abs=1e-9), option["name"]
            assert rate0 >= 0.99, (source["source"], option["name"], rate0)  # the bar on four-rooms
            assert reach_rate(grid, option, doc["slip"]) == pytest.approx(reported["reach_rate"], abs=1e-9)
            checked += 1
    assert checked >= 5  # the four hallways and the goal, at least


def test_the_independent_grid_can_fail():
    """A policy that walks into a wall never reaches: the reimplementation is not vacuous."""
    env = subgoal.make("two-rooms", slip=0.0)
    graph = subgoal.TransitionGraph.from_model(env)
    options, _ = subgoal.build_options(subgoal.oracle_subgoals(env), graph, env.grid_map.goal, env.num_actions)
    subgoal.plan_option_policies(env, options)
    doc = json.loads(options.to_json(env))
    grid = FileGrid(doc)
    assert reach_rate(grid, doc["options"][0], 0.0) == pytest.approx(1.0)
    for row in doc["options"][0]["policy"]:
        row["actions"] = [0]  # up, everywhere: stuck against the top wall
    assert reach_rate(grid, doc["options"][0], 0.0) < 0.5


# --- the schema, every writer, and broken files ---------------------------------------------

def test_every_writer_matches_the_schema_and_loads(validator, four_rooms_export, tmp_path):
    out, summary = four_rooms_export
    files = [os.path.join(out, s["file"]) for s in summary["sources"]]
    env = subgoal.make("four-rooms", slip=0.1)
    graph = subgoal.TransitionGraph.from_model(env)
    options, _ = subgoal.build_options(subgoal.oracle_subgoals(env), graph, env.grid_map.goal, env.num_actions)
    subgoal.plan_option_policies(env, options)
    values = [np.linspace(-1.0, k, env.num_states) for k in range(options.num_extended)]
    options.save(str(tmp_path / "python-env.json"), env, source="ground-truth", values=values, settings={"seed": 3})
    options.save(str(tmp_path / "python-map.json"), env.grid_map)
    files += [str(tmp_path / "python-env.json"), str(tmp_path / "python-map.json")]
    for path in files:
        with open(path) as f:
            doc = json.load(f)
        validator.validate(doc)
        loaded = subgoal.load_options(path)
        assert loaded.num_extended == len(doc["options"]) and loaded.num_states == len(doc["states"])
    record = subgoal.load_option_file(str(tmp_path / "python-env.json"))
    assert record["slip"] == 0.1 and record["source"]["producer"] == "python"
    assert record["source"]["settings"] == {"seed": "3"} and len(record["values"]) == options.num_extended
    assert all(np.array_equal(a, b) for a, b in zip(record["values"], values))
    assert record["options"] == options and record["map"].name == "four-rooms-v1"
    assert subgoal.load_option_file(str(tmp_path / "python-map.json"))["slip"] is None
    with open(files[0]) as f:
        cli_doc = json.load(f)
    assert cli_doc["source"]["producer"] == "subgoal options"
    assert cli_doc["source"]["settings"]["option_policy"] == "task-independent"
    assert all(len(o["values"]) == 104 for o in cli_doc["options"])


def broken_variants(doc):
    """(what, document) pairs that the schema rejects."""
    def edit(what, change):
        d = copy.deepcopy(doc)
        change(d)
        return what, d
    return [
        edit("a newer format version", lambda d: d.update(format_version=3)),
        edit("no state table", lambda d: d.pop("states")),
        edit("an action id out of range", lambda d: d["options"][0]["policy"][0].update(actions=[7])),
        edit("a beta above 1", lambda d: d["options"][0]["termination"].__setitem__(0, 1.5)),
        edit("a slip above 1", lambda d: d.update(slip=2.0)),
        edit("an unknown key", lambda d: d.update(optoins=[])),
        edit("a wrong action encoding", lambda d: d["actions"][0].update(move=[1, 0])),
        edit("a subgoal that is a string", lambda d: d["options"][0].update(subgoal="hallway")),
    ]


def test_broken_files_are_rejected_by_the_schema_and_the_loader(validator, tmp_path):
    env = subgoal.make("two-rooms", slip=0.0)
    graph = subgoal.TransitionGraph.from_model(env)
    options, _ = subgoal.build_options(subgoal.oracle_subgoals(env), graph, env.grid_map.goal, env.num_actions)
    subgoal.plan_option_policies(env, options)
    doc = json.loads(options.to_json(env))
    validator.validate(doc)
    for what, bad in broken_variants(doc):
        assert not validator.is_valid(bad), what
        path = tmp_path / "broken.json"
        path.write_text(json.dumps(bad))
        with pytest.raises(ValueError):
            subgoal.load_options(str(path))
    # Consistency the schema cannot express, checked by the loader alone.
    for what, change in [
        ("a state id beyond the map", lambda d: d["options"][0]["initiation"].append(len(d["states"]))),
        ("a table that is not the map's", lambda d: d["states"].reverse()),
        ("map text that does not parse", lambda d: d["map"].update(text="name x\n#S#\n")),
        ("a subgoal cell that is not its state's", lambda d: d["options"][0]["subgoal"].update(cell=[0, 0])),
    ]:
        bad = copy.deepcopy(doc)
        change(bad)
        path = tmp_path / "inconsistent.json"
        path.write_text(json.dumps(bad))
        with pytest.raises(ValueError):
            subgoal.load_options(str(path))


def test_version_1_files_load_but_fail_the_version_2_schema(validator):
    path = os.path.join(os.path.dirname(__file__), "..", "fuzz", "corpus", "options_json", "v1-ground-truth.json")
    with open(path) as f:
        assert not validator.is_valid(json.load(f))
    assert subgoal.load_options(path, "two-rooms").num_extended == 0
    with pytest.raises(ValueError, match="load_options"):
        subgoal.load_option_file(path)
