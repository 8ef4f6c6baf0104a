#!/usr/bin/env python3
"""The neighbourhood measurement of docs/heading-rooms.md, from scratch.

usage: PYTHONPATH=build/apps/python heading_rooms.py neighbourhoods [--quick]

For each map (heading:four-rooms and the heading:rooms-v1 development maps of seeds 0..19) and
each agent seed (1..3): the plain Q agent of docs/examples/heading_rooms.py (alpha 0.5, gamma
0.95, epsilon 0.1, Q = 0, the env's default rewards, slip 0.1) learns for 150 episodes, and its
experience is logged into free-energy (q="caller": the agent's table), betweenness and q-cut, once
with the 'cells' neighbourhood (Source(name, map=env): the cells within one king move, under every
heading) and once with the 'moves' one (the states the three actions reach: env.edges("moves")).
Each source's final subgoals are scored as `subgoal compare` scores heading rooms: each subgoal
counts as its cell, and F1@1 is the library's (docs/specification.md, "Detector metrics":
Chebyshev tolerance 1, the goal never correct). Prints the mean over maps of the per-map mean
over seeds, with a 95% Student-t interval over maps, and the subgoal cells per run.
--quick: four-rooms and dev seeds 0..3, one agent seed (the test's size)."""
import sys

import numpy as np

import subgoal

NAMES = ["free-energy", "betweenness", "q-cut"]
T975 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 19: 2.093, 20: 2.086}


class PlainQ:
    def __init__(self, num_states, num_actions, seed, alpha=0.5, gamma=0.95, epsilon=0.1):
        self.q = np.zeros((num_states, num_actions))
        self.alpha, self.gamma, self.epsilon = alpha, gamma, epsilon
        self.rng = np.random.default_rng(seed)

    def act(self, s):
        if self.rng.random() < self.epsilon:
            return int(self.rng.integers(self.q.shape[1]))
        row = self.q[s]
        return int(self.rng.choice(np.flatnonzero(row == row.max())))

    def update(self, s, a, r, s2, terminated):
        target = r if terminated else r + self.gamma * self.q[s2].max()
        self.q[s, a] += self.alpha * (target - self.q[s, a])


def f1_at_1(env, subgoals):
    """The library's F1 at tolerance 1 on the subgoals' cells (heading dropped, each cell once)."""
    grid = env.grid_map
    goal = env.state_to_cell(4 * grid.goal)
    cells = sorted({env.state_to_cell(int(s)) for s in subgoals})
    groups = [[grid.coords()[c] for c in g] for g in grid.bottleneck_groups()]
    near = lambda c, g: any(max(abs(c[0] - r), abs(c[1] - k)) <= 1 for r, k in g)  # noqa: E731
    correct = sum(c != goal and any(near(c, g) for g in groups) for c in cells)
    precision = correct / len(cells) if cells else 0.0
    recall = sum(any(c != goal and near(c, g) for c in cells) for g in groups) / len(groups)
    return (2 * precision * recall / (precision + recall) if precision + recall > 0 else 0.0), len(cells)


def run(name, seed):
    env = subgoal.HeadingEnv(name, slip=0.1)
    sources = {}
    for source in NAMES:
        q = "caller" if source == "free-energy" else "sarsa"
        sources[(source, "cells")] = subgoal.Source(source, map=env, q=q)
        sources[(source, "moves")] = subgoal.Source(source, num_states=env.num_states, num_actions=env.num_actions,
                                                    edges=env.edges("moves"), q=q)
    agent = PlainQ(env.num_states, env.num_actions, seed)
    for episode in range(150):
        s, _ = env.reset(seed=1000 * seed + episode)
        for (source, _), src in sources.items():
            src.begin_episode(s, **({"q": agent.q, "epsilon": agent.epsilon} if source == "free-energy" else {}))
        while True:
            a = agent.act(s)
            s2, r, terminated, truncated, _ = env.step(a)
            agent.update(s, a, r, s2, terminated)
            for (source, _), src in sources.items():
                extra = {"q": agent.q, "epsilon": agent.epsilon} if source == "free-energy" else {}
                src.observe(s, a, r, s2, terminated, truncated, **extra)
            s = s2
            if terminated or truncated:
                break
        for src in sources.values():
            src.end_episode()
    return {key: f1_at_1(env, src.subgoals()) for key, src in sources.items()}


def interval(values):
    values = np.asarray(values, dtype=float)
    if len(values) < 2:
        return f"{values.mean():.2f}"
    half = T975.get(len(values) - 1, 2.0) * values.std(ddof=1) / np.sqrt(len(values))
    return f"{values.mean():.2f} [{max(0.0, values.mean() - half):.2f}, {min(1.0, values.mean() + half):.2f}]"


def neighbourhoods(quick):
    maps = ["heading:four-rooms"] + [f"heading:rooms-v1:seed={k}" for k in range(4 if quick else 20)]
    seeds = [1] if quick else [1, 2, 3]
    per_map = {}
    for name in maps:
        results = [run(name, seed) for seed in seeds]
        for key in results[0]:
            f1 = np.mean([r[key][0] for r in results])
            count = np.mean([r[key][1] for r in results])
            per_map.setdefault(key, []).append((f1, count))
    print(f"{len(maps)} maps x {len(seeds)} agent seeds x 150 episodes")
    print("| source | neighbourhood | F1@1 | subgoal cells per run |")
    print("|---|---|---|---|")
    for source in NAMES:
        for kind in ("cells", "moves"):
            rows = per_map[(source, kind)]
            print(f"| `{source}` | {kind} | {interval([f for f, _ in rows])} | "
                  f"{np.mean([c for _, c in rows]):.1f} |")


def main():
    if len(sys.argv) < 2 or sys.argv[1] != "neighbourhoods" or sys.argv[2:] not in ([], ["--quick"]):
        sys.exit(__doc__)
    neighbourhoods(sys.argv[2:] == ["--quick"])


if __name__ == "__main__":
    main()
