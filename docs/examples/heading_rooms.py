"""docs/heading-rooms.md, the worked example: a Q agent written in plain Python learns MiniGrid-style
four rooms (state = cell x heading; turn left, turn right, forward), its experience is logged into
three sources step by step, and they find the doors. Run by CTest; its output is checked."""
# [env]
import numpy as np

import subgoal

env = subgoal.HeadingEnv("four-rooms", slip=0.1)  # or "heading:rooms-v1:seed=3", a GridMap, map text
cells = env.grid_map.num_states
print(f"{env.grid_map.name}: {cells} cells x 4 headings = {env.num_states} states, {env.num_actions} actions")
s, info = env.reset(seed=1)
print(f"start state {s}: cell {info['cell']}, heading {info['heading']} (0 up, 1 right, 2 down, 3 left)")
# [env]


# [agent]
class PlainQ:
    """Textbook one-step Q-learning with epsilon-greedy exploration and random tie-breaking."""

    def __init__(self, num_states: int, num_actions: int, seed: int, alpha=0.5, gamma=0.95, epsilon=0.1):
        self.q = np.zeros((num_states, num_actions))
        self.alpha, self.gamma, self.epsilon = alpha, gamma, epsilon
        self.rng = np.random.default_rng(seed)

    def act(self, s: int) -> int:
        if self.rng.random() < self.epsilon:
            return int(self.rng.integers(self.q.shape[1]))
        row = self.q[s]
        return int(self.rng.choice(np.flatnonzero(row == row.max())))

    def update(self, s: int, a: int, r: float, s2: int, terminated: bool) -> None:
        target = r if terminated else r + self.gamma * self.q[s2].max()
        self.q[s, a] += self.alpha * (target - self.q[s, a])
# [agent]


# [log]
# Sources on the heading rooms: Source(name, map=env) sees the (cell, heading) states through the
# state-graph path, with the 'cells' neighbourhood (docs/heading-rooms.md). Free-energy reads the
# agent's own Q table (q="caller": the table after its update for each step, and its epsilon).
names = ["betweenness", "q-cut", "free-energy"]
sources = {name: subgoal.Source(name, map=env, q="caller" if name == "free-energy" else "sarsa") for name in names}
agent = PlainQ(env.num_states, env.num_actions, seed=1)
reached = []
for episode in range(150):
    s, _ = env.reset(seed=1000 + episode)
    for name, source in sources.items():
        source.begin_episode(s, **({"q": agent.q, "epsilon": agent.epsilon} if name == "free-energy" else {}))
    while True:
        a = agent.act(s)
        s2, r, terminated, truncated, _ = env.step(a)
        agent.update(s, a, r, s2, terminated)
        for name, source in sources.items():
            extra = {"q": agent.q, "epsilon": agent.epsilon} if name == "free-energy" else {}
            source.observe(s, a, r, s2, terminated, truncated, **extra)
        s = s2
        if terminated or truncated:
            break
    for source in sources.values():
        source.end_episode()
    reached.append(terminated)
print(f"the agent reached the goal in {sum(reached)} of {len(reached)} episodes, {sum(reached[-50:])} of the last 50")
# [log]


# [doors]
# A subgoal (cell, heading) counts as its cell; the doors are the doorway cells under any heading.
door_cells = sorted({env.state_to_cell(s) for group in env.ground_truth() for s in group})
print(f"doors: {door_cells}")


def near_a_door(cell):
    return any(max(abs(cell[0] - d[0]), abs(cell[1] - d[1])) <= 1 for d in door_cells)


for name, source in sources.items():
    found = sorted({env.state_to_cell(int(s)) for s in source.subgoals()})
    near = sum(near_a_door(c) for c in found)
    doors_hit = sum(any(max(abs(c[0] - d[0]), abs(c[1] - d[1])) <= 1 for c in found) for d in door_cells)
    print(f"{name:12s} {len(found):2d} subgoal cells, {near:2d} within one cell of a door; doors found {doors_hit} of 4")
# [doors]
