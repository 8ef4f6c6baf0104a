"""docs/python.md, from `import subgoal` to a Python agent learning four-rooms with options it
discovered from its own logged experience. Run by CTest; its output is checked."""
# [env]
import numpy as np

import subgoal

FOUR_ROOMS = subgoal.GridMap.builtin("four-rooms").to_text()


class PlainGridEnv:
    """A grid world written in plain Python with Gymnasium's reset/step signatures: walls '#',
    start 'S', goal 'G', other cells free; moves up/down/left/right; with probability `slip` a
    random move instead; -1 per step, +10 at the goal; a time limit sets `truncated`."""

    MOVES = [(-1, 0), (1, 0), (0, -1), (0, 1)]

    def __init__(self, text, slip=0.1, max_episode_steps=500):
        rows = [line for line in text.splitlines() if line and line[0] == "#"]  # skip directives
        self.cells = [(r, c) for r, line in enumerate(rows) for c, ch in enumerate(line) if ch != "#"]
        self.index = {cell: s for s, cell in enumerate(self.cells)}  # row-major ids, like subgoal's
        self.start = next(self.index[(r, c)] for r, line in enumerate(rows) for c, ch in enumerate(line) if ch == "S")
        self.goal = next(self.index[(r, c)] for r, line in enumerate(rows) for c, ch in enumerate(line) if ch == "G")
        self.num_states, self.num_actions = len(self.cells), 4
        self.slip, self.max_episode_steps = slip, max_episode_steps
        self.rng = subgoal.Rng(0)

    def reset(self, *, seed=None, options=None):
        if seed is not None:
            self.rng = subgoal.Rng(seed)
        self.state, self.steps = self.start, 0
        return self.state, {}

    def step(self, action):
        if self.rng.uniform() < self.slip:
            action = self.rng.below4()
        r, c = self.cells[self.state]
        dr, dc = self.MOVES[action]
        self.state = self.index.get((r + dr, c + dc), self.state)  # walls: stay
        self.steps += 1
        terminated = self.state == self.goal
        truncated = not terminated and self.steps >= self.max_episode_steps
        return self.state, (10.0 if terminated else -1.0), terminated, truncated, {}
# [env]


# [agent]
def epsilon_greedy(q_row, epsilon, rng, allowed=None):
    """Greedy with random ties; `allowed` restricts the choice (options that can start here)."""
    actions = np.flatnonzero(allowed) if allowed is not None else np.arange(len(q_row))
    if rng.uniform() < epsilon:
        return int(actions[rng.below(len(actions))])
    values = q_row[actions]
    best = actions[values == values.max()]
    return int(best[rng.below(len(best))])


def q_learning(env, episodes, rng, log=None, epsilon=0.2, lr=0.2, gamma=0.95):
    """Tabular Q-learning on any env with Gymnasium's signatures; appends each transition to `log`.
    When env is an OptionsWrapper, actions include its options and this is SMDP Q-learning:
    the target of an option that ran k steps is R + gamma^k max Q(s', .)."""
    q = np.zeros((env.num_states, env.action_space.n if hasattr(env, "action_space") else env.num_actions))
    steps = []
    for episode in range(episodes):
        s, _ = env.reset()
        total = 0
        while True:
            mask = np.array(env.action_mask(s)) if hasattr(env, "action_mask") else None
            a = epsilon_greedy(q[s], epsilon, rng, mask)
            s2, r, terminated, truncated, info = env.step(a)
            k = info.get("duration", 1)
            target = r if terminated else r + gamma ** k * q[s2].max()
            q[s, a] += lr * (target - q[s, a])
            if log is not None:
                log.append((episode, s, a, r, s2, terminated, truncated))
            total += k
            s = s2
            if terminated or truncated:
                break
        steps.append(total)
    return q, steps
# [agent]


# [explore]
env = PlainGridEnv(FOUR_ROOMS, slip=0.1)
env.reset(seed=1)
rows: list[tuple] = []
q, steps = q_learning(env, 100, subgoal.Rng(1), log=rows)
log = {name: np.array([row[i] for row in rows]) for i, name in enumerate(subgoal.TRANSITION_COLUMNS)}
print(f"explored: {len(rows)} transitions in 100 episodes; last 10 episodes took {np.mean(steps[-10:]):.1f} steps")
# [explore]

# [detect]
grid = subgoal.GridMap.builtin("four-rooms")  # the same layout: geometry and ground truth
source = subgoal.Source("free-energy", grid, seed=1)
source.observe_batch(**log)
cells = [grid.cell(s) for s in source.subgoals()]
doorways = [grid.cell(s) for group in grid.bottleneck_groups() for s in group]
near = [c for c in cells if min(max(abs(c[0] - d[0]), abs(c[1] - d[1])) for d in doorways) <= 1]
print(f"free-energy subgoals: {cells}")
print(f"{len(near)} of {len(cells)} within one cell of a doorway")
# [detect]

# [options]
graph = subgoal.TransitionGraph(env.num_states)
graph.add_batch(log["state"], log["next_state"])
options, info = subgoal.build_options(source.subgoals(), graph, env.goal, env.num_actions)
subgoal.learn_option_policies(options, log["state"], log["action"], log["reward"], log["next_state"],
                              log["terminated"], log["truncated"])
print(f"options: {[options[k].name for k in range(4, len(options))]}, skipped (the goal): {info['skipped_goal'].tolist()}")
# [options]

# [learn]
def mean_steps(wrap, seed):
    base = PlainGridEnv(FOUR_ROOMS, slip=0.1)
    run_env = subgoal.OptionsWrapper(base, options, discount=0.95, max_option_steps=30, seed=seed) if wrap else base
    run_env.reset(seed=seed)
    _, steps = q_learning(run_env, 60, subgoal.Rng(seed))
    return np.mean(steps[:20]), np.mean(steps[-20:])


for label, wrap in (("primitives only", False), ("primitives + options", True)):
    runs = [mean_steps(wrap, seed) for seed in range(10, 15)]
    first, last = np.mean([r[0] for r in runs]), np.mean([r[1] for r in runs])
    print(f"{label:21s}: steps per episode {first:6.1f} (episodes 1-20) -> {last:5.1f} (episodes 41-60), 5 seeds")
# [learn]

# [graph]
class RingOfRooms:
    """An env without coordinates: 4 rooms of 8 states (cliques) in a ring, room r joined to room
    r+1 through one bridge state (ids 32-35). Action a moves to the a-th neighbour, if any."""

    def __init__(self, rooms=4, size=8):
        n = rooms * size
        pairs = [(a, b) for r in range(rooms) for a in range(r * size, (r + 1) * size) for b in range(a + 1, (r + 1) * size)]
        pairs += [p for r in range(rooms) for p in ((r * size + size - 1, n + r), (n + r, (r + 1) % rooms * size))]
        self.edges = np.array(pairs)  # the neighbourhood graph, (E, 2) state ids
        self.num_states = n + rooms
        self.neighbours = [sorted({b for a, b in pairs if a == s} | {a for a, b in pairs if b == s}) for s in range(self.num_states)]
        self.num_actions = max(len(x) for x in self.neighbours)

    def reset(self, *, seed=None, options=None):
        self.state, self.steps = 18, 0
        return self.state, {}

    def step(self, action):
        if action < len(self.neighbours[self.state]):
            self.state = self.neighbours[self.state][action]
        self.steps += 1
        terminated = self.state == 2
        return self.state, (10.0 if terminated else -1.0), terminated, not terminated and self.steps >= 300, {}


ring = RingOfRooms()
rows = []
q_learning(ring, 100, subgoal.Rng(1), log=rows)
ring_log = {name: np.array([row[i] for row in rows]) for i, name in enumerate(subgoal.TRANSITION_COLUMNS)}
for name in ("free-energy", "betweenness"):
    source = subgoal.Source(name, num_states=ring.num_states, num_actions=ring.num_actions, edges=ring.edges, seed=1)
    source.observe_batch(**ring_log)
    print(f"ring of rooms, {name}: subgoals {source.subgoals().tolist()} (bridges 32-35 join 7|0, 15|8, 23|16, 31|24)")
# [graph]
