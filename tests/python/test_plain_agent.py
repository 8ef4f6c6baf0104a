"""A plain tabular Q agent that the library did not write or tune, driven through the OptionsWrapper
with the defaults third-party agents ship with (goal-only reward: 0 per step, +1 at the goal; Q = 0;
gamma 0.99; epsilon 0.1; step size 0.1), on four-rooms from the top-left corner to the
bottom-right one. Given the recommended options (ground truth, task-independent policies,
initiation sets of the 6 states nearest each hallway; docs/when-options-help.md) it must reach the
goal at least as often as with primitives and take fewer steps per episode (95% intervals apart)."""
import math

import numpy as np

import subgoal

EPISODES = 100
SEEDS = range(1, 21)


class PlainQ:
    """Textbook one-step Q-learning over whatever actions the env offers, ties broken at random.
    An option counts as one action: its reward is the wrapper's discounted return."""

    def __init__(self, num_states, num_actions, seed, alpha=0.1, gamma=0.99, epsilon=0.1):
        self.q = np.zeros((num_states, num_actions))
        self.alpha, self.gamma, self.epsilon = alpha, gamma, epsilon
        self.rng = np.random.default_rng(seed)

    def act(self, s, mask):
        allowed = np.flatnonzero(mask)
        if self.rng.random() < self.epsilon:
            return int(self.rng.choice(allowed))
        values = self.q[s, allowed]
        return int(self.rng.choice(allowed[values == values.max()]))

    def update(self, s, a, r, s2, terminated, mask2):
        target = r if terminated else r + self.gamma * self.q[s2, np.flatnonzero(mask2)].max()
        self.q[s, a] += self.alpha * (target - self.q[s, a])


def corner_env():
    env = subgoal.make("four-rooms", step_reward=0.0, goal_reward=1.0, wall_reward=0.0)
    assert env.state_to_cell(env.grid_map.start) == (1, 1) and env.state_to_cell(env.grid_map.goal) == (11, 11)
    return env


def recommended_options(env):
    graph = subgoal.TransitionGraph.from_model(env)
    options, _ = subgoal.build_options(subgoal.oracle_subgoals(env), graph, env.grid_map.goal, env.num_actions,
                                       initiation="nearest", nearest_k=6)
    subgoal.plan_option_policies(env, options)  # task-independent: blind to the goal
    return options


def run(seed, with_options):
    env = corner_env()
    if with_options:
        agent_env = subgoal.OptionsWrapper(env, recommended_options(env), discount=0.99, seed=seed)
        mask_of = agent_env.action_mask
    else:
        agent_env = env
        mask_of = lambda s: [True] * env.num_actions  # noqa: E731
    agent = PlainQ(env.num_states, len(mask_of(0)), seed)
    reached, steps = 0, []
    for episode in range(EPISODES):
        s, _ = agent_env.reset(seed=seed * 1000 + episode)
        s, total = int(s), 0
        while True:
            a = agent.act(s, mask_of(s))
            s2, r, terminated, truncated, info = agent_env.step(a)
            s2 = int(s2)
            total += info.get("duration", 1)  # primitive steps, whatever the agent chose
            agent.update(s, a, r, s2, terminated, mask_of(s2))
            s = s2
            if terminated or truncated:
                break
        reached += int(terminated)
        steps.append(total)
    return reached, float(np.mean(steps))


def interval(values):
    values = np.asarray(values, dtype=float)
    half = 2.093 * values.std(ddof=1) / math.sqrt(len(values))  # Student t, 19 degrees of freedom
    return values.mean() - half, values.mean(), values.mean() + half


def test_a_plain_q_agent_learns_faster_with_the_recommended_options():
    primitives = [run(seed, False) for seed in SEEDS]
    options = [run(seed, True) for seed in SEEDS]
    reach_p, reach_o = interval([r for r, _ in primitives]), interval([r for r, _ in options])
    steps_p, steps_o = interval([s for _, s in primitives]), interval([s for _, s in options])
    print(f"episodes reaching the goal (of {EPISODES}): primitives {reach_p[1]:.1f} [{reach_p[0]:.1f}, "
          f"{reach_p[2]:.1f}], options {reach_o[1]:.1f} [{reach_o[0]:.1f}, {reach_o[2]:.1f}]; steps per episode: "
          f"primitives {steps_p[1]:.1f} [{steps_p[0]:.1f}, {steps_p[2]:.1f}], options {steps_o[1]:.1f} "
          f"[{steps_o[0]:.1f}, {steps_o[2]:.1f}]")
    assert reach_o[1] >= reach_p[1]  # at least as many episodes reach the goal
    assert steps_o[2] < steps_p[0]   # fewer steps per episode: the intervals do not overlap
