"""Gymnasium-style envs and helpers written in Python (Gymnasium itself is not a dependency).

Everything here works with any env that has Gymnasium's method signatures and integer
observations (state ids): ``reset(*, seed=None, options=None) -> (obs, info)`` and
``step(action) -> (obs, reward, terminated, truncated, info)``.
"""
from __future__ import annotations

from ._subgoal import GridEnv as _GridEnv
from ._subgoal import HeadingEnv as _HeadingEnv
from ._subgoal import Rng

_STREAM_OPTIONS = 0x6F7074696F6E73  # separates the wrapper's draws from the env's for one seed


class Discrete:
    """A finite space {0, ..., n-1}, like ``gymnasium.spaces.Discrete`` (n, sample, contains)."""

    def __init__(self, n: int, seed: int | None = None):
        if n < 1:
            raise ValueError(f"Discrete: n must be >= 1, got {n}")
        self.n = int(n)
        self._rng = Rng(0 if seed is None else seed)

    def sample(self) -> int:
        return self._rng.below(self.n)

    def seed(self, seed: int) -> None:
        self._rng = Rng(seed)

    def contains(self, x) -> bool:
        try:
            return 0 <= int(x) < self.n and int(x) == x
        except (TypeError, ValueError):
            return False

    def __repr__(self) -> str:
        return f"Discrete({self.n})"


def _add_spaces(env) -> None:
    """Gymnasium's observation_space and action_space on one of the library's envs."""
    env.observation_space = Discrete(env.num_states)
    env.action_space = Discrete(env.num_actions)


class GridEnv(_GridEnv):
    __doc__ = _GridEnv.__doc__

    def __init__(self, map, **kwargs):
        super().__init__(map, **kwargs)
        _add_spaces(self)


class HeadingEnv(_HeadingEnv):
    __doc__ = _HeadingEnv.__doc__

    def __init__(self, map, **kwargs):
        super().__init__(map, **kwargs)
        _add_spaces(self)


def make(name: str, **kwargs) -> GridEnv | HeadingEnv:
    """A built-in room (or map text) as an env, like ``gymnasium.make``: a HeadingEnv for a
    ``heading:NAME`` name, else a GridEnv; kwargs go to the env."""
    if name.startswith("heading:"):
        return HeadingEnv(name, **kwargs)
    return GridEnv(name, **kwargs)


def _num_actions(env) -> int:
    if hasattr(env, "num_actions"):
        return int(env.num_actions)
    return int(env.action_space.n)


class OptionsWrapper:
    """An env whose actions are the primitives plus the options of an OptionSet.

    ``step(k)`` with k < num_actions takes primitive action k. With k >= num_actions it runs option
    k from the current state until the option terminates (beta), the episode terminates, or the
    base env truncates, and returns ``(obs, R, terminated, truncated, info)`` with
    ``R = sum_i discount**i r_i`` and ``info['duration']`` = the number of primitive steps (the SMDP
    quantities). Per primitive step the draws are those of the library's ``execute_option``: the
    policy draw, the env step, then (unless the episode terminated) the termination draw.
    ``info['ended_by']`` is 'primitive', 'option_terminated', 'episode_terminated', 'truncated',
    'step_limit' (``max_option_steps`` reached) or 'interrupted' (see ``interrupt``). Starting an option outside its initiation set
    raises ValueError; ``action_mask(obs)`` tells which actions are available.
    ``info['steps']`` lists the primitive steps ``(s, a, r, s2)`` the action took, so that a
    learner sees every one (``OptionLearner.learn_option``, ``run_option_episode``).
    ``rng``: draw from this ``subgoal.Rng`` (e.g. one shared with the env and a learner) instead
    of the wrapper's own; ``reset(seed=)`` then leaves it alone.
    ``interrupt``: a callable ``interrupt(state, action) -> bool`` asked at every state an option
    reaches without terminating (Sutton, Precup & Singh 1999, section 6). True stops the option
    there, ``ended_by`` 'interrupted', and the agent chooses again. Give it your agent's rule, e.g.
    "the option's value at that state is below the best available action's".
    """

    def __init__(self, env, options, discount: float = 0.9, max_option_steps: int | None = None,
                 seed: int = 0, rng: Rng | None = None, interrupt=None):
        if not 0.0 <= discount <= 1.0:
            raise ValueError(f"discount: {discount} is outside [0, 1]")
        if max_option_steps is not None and max_option_steps < 1:
            raise ValueError("max_option_steps: must be >= 1 or None")
        if options.num_actions != _num_actions(env):
            raise ValueError(f"options: built for {options.num_actions} actions, the env has {_num_actions(env)}")
        self.env = env
        self.options = options
        self.discount = float(discount)
        self.max_option_steps = max_option_steps
        self.interrupt = interrupt
        self.num_primitives = options.num_actions
        self.num_actions = len(options)
        self.action_space = Discrete(self.num_actions)
        self.observation_space = getattr(env, "observation_space", None)
        self._shared_rng = rng is not None
        self._rng = rng if rng is not None else Rng(seed ^ _STREAM_OPTIONS)
        self._obs: int | None = None

    @property
    def num_states(self) -> int:
        return self.options.num_states

    def reset(self, *, seed: int | None = None, options=None):
        if seed is not None and not self._shared_rng:
            self._rng = Rng(seed ^ _STREAM_OPTIONS)
        obs, info = self.env.reset(seed=seed, options=options)
        self._obs = int(obs)
        return obs, info

    def action_mask(self, obs=None):
        """A bool list: which of the wrapper's actions can start in obs (default: the current state)."""
        s = self._obs if obs is None else int(obs)
        mask = [False] * self.num_actions
        for k in self.options.available(s):
            mask[int(k)] = True
        return mask

    def step(self, action):
        if self._obs is None:
            raise RuntimeError("step: call reset() first")
        k = int(action)
        if not 0 <= k < self.num_actions:
            raise IndexError(f"action {action} is outside [0, {self.num_actions})")
        if k < self.num_primitives:
            s = self._obs
            obs, reward, terminated, truncated, info = self.env.step(k)
            self._obs = int(obs)
            info = dict(info)
            info.update(duration=1, option=k, ended_by="primitive", steps=[(s, k, reward, self._obs)])
            return obs, reward, terminated, truncated, info
        option = self.options[k]
        s = self._obs
        if not option.can_start(s):
            raise ValueError(f"option {k} ({option.name}) cannot start in state {s}")
        total, weight, duration, steps = 0.0, 1.0, 0, []
        while True:
            a = option.act(s, self._rng)
            obs, reward, terminated, truncated, info = self.env.step(a)
            total += weight * reward
            weight *= self.discount
            duration += 1
            steps.append((s, a, reward, int(obs)))
            s = int(obs)
            if terminated:
                ended = "episode_terminated"
                break
            if option.terminates(s, self._rng):
                ended = "option_terminated"
                break
            if truncated:
                ended = "truncated"
                break
            if self.max_option_steps is not None and duration >= self.max_option_steps:
                ended = "step_limit"
                break
            if self.interrupt is not None and self.interrupt(s, k):
                ended = "interrupted"
                break
        self._obs = s
        info = dict(info)
        info.update(duration=duration, option=k, ended_by=ended, steps=steps)
        return obs, total, terminated, truncated, info

    def __getattr__(self, name):
        # Everything else (grid_map, state_to_cell, ...) is the base env's.
        return getattr(self.env, name)


def run_episode(env, learner, rng: Rng, max_steps: int | None = None, observers=()):
    """One episode of ``learner`` (e.g. an OptionLearner, or anything with begin_episode / act /
    learn / end_episode) on a Gymnasium-style ``env`` with state-id observations, in the order of
    the library's C++ loop: choose a; step; choose a' unless terminated; learn; observers. When
    ``env`` is an OptionsWrapper the learner drives its base env (the library's learners execute
    options themselves). ``max_steps`` adds a step limit (truncated) on top of the env's own.
    Each observer gets ``begin_episode(s)`` at the start (when it has one), then
    ``observe(s, a, r, s2, terminated, truncated, next_action)`` after every step, then
    ``end_episode()`` (when it has one): a ``Source`` (q='sarsa') is an observer as it is.
    Returns (steps, undiscounted return, terminated)."""
    base = env.env if isinstance(env, OptionsWrapper) else env
    s, _ = base.reset()
    s = int(s)
    learner.begin_episode(s)
    for o in observers:
        if hasattr(o, "begin_episode"):
            o.begin_episode(s)
    a = learner.act(s, rng)
    steps, total = 0, 0.0
    while True:
        s2, r, terminated, truncated, _ = base.step(a)
        s2 = int(s2)
        steps += 1
        truncated = bool(truncated) or (not terminated and max_steps is not None and steps >= max_steps)
        a2 = -1 if terminated else learner.act(s2, rng)
        learner.learn(s, a, r, s2, bool(terminated), truncated, a2)
        for o in observers:
            o.observe(s, a, r, s2, bool(terminated), truncated, a2)
        total += r
        if terminated or truncated:
            break
        s, a = s2, a2
    learner.end_episode()
    for o in observers:
        if hasattr(o, "end_episode"):
            o.end_episode()
    return steps, total, bool(terminated)


def run_option_episode(wrapper: OptionsWrapper, learner, rng: Rng):
    """One episode of the library's ``OptionLearner`` on an ``OptionsWrapper``: the wrapper runs
    the options, the learner picks them (``choose_option``) and learns from every primitive step
    of each (``learn_option`` with ``info['steps']``). The pick at s' comes before the updates,
    as in the library's loop. With one ``Rng`` shared by the base env (``GridEnv.use_rng``), the
    wrapper (``rng=``) and this call, SMDP SARSA, SMDP Q-learning and intra-option Q-learning get
    the Q table of the C++ loop bit for bit (docs/python.md). The learner must be created with
    ``learn_option_policies=False`` (the wrapper executes its own options).
    Returns (decisions, primitive steps, undiscounted return, terminated)."""
    s, _ = wrapper.reset()
    s = int(s)
    learner.begin_episode(s)
    o = learner.choose_option(s, rng)
    decisions, steps, total = 0, 0, 0.0
    while True:
        s2, _, terminated, truncated, info = wrapper.step(o)
        s2 = int(s2)
        decisions += 1
        steps += len(info["steps"])
        total += sum(step[2] for step in info["steps"])
        o2 = -1 if terminated else learner.choose_option(s2, rng)
        learner.learn_option(info["steps"], info["ended_by"], o2, rng, terminated=bool(terminated),
                             truncated=bool(truncated))
        if terminated or truncated:
            break
        o = o2
    learner.end_episode()
    return decisions, steps, total, bool(terminated)
