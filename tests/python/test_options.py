"""Options from subgoals, option objects, JSON files, the options wrapper and the learners."""
import numpy as np
import pytest

import subgoal


@pytest.fixture(scope="module")
def four_rooms():
    env = subgoal.make("four-rooms", slip=0.0)
    graph = subgoal.TransitionGraph.from_model(env)
    hallways = subgoal.oracle_subgoals(env)
    options, info = subgoal.build_options(hallways, graph, env.grid_map.goal, env.num_actions)
    subgoal.plan_option_policies(env, options)
    return env, options, info


def test_build_options_and_arrays(four_rooms):
    env, options, info = four_rooms
    assert len(options) == 4 + len(info["built"]) and options.num_extended == len(info["built"])
    o = options[4]
    assert o.subgoal == info["built"][0] and not o.is_primitive and options[0].is_primitive
    assert o.policy_table.shape == (env.num_states, 4)
    assert np.allclose(o.policy_table.sum(axis=1), 1.0)
    mask = o.initiation_mask
    assert mask.dtype == bool and mask.sum() == len(o.initiation_set)
    beta = o.termination_probabilities
    assert beta[o.subgoal] == 1.0 and np.all(beta[o.initiation_set] == 0.0)
    s = int(o.initiation_set[0])
    assert o.can_start(s) and o.termination(s) == 0.0
    assert np.array_equal(o.policy(s), o.policy_table[s])
    assert 4 in set(options.available(s).tolist())


def _reference_option_learning(options, log, num_states, num_actions, discount=0.95, learning_rate=0.1, passes=10):
    """learn_option_policies written out (options/option_policy.hpp): per subgoal option, from every
    logged transition whose state is in its initiation set, Q(s,a) += lr (target - Q(s,a)) with
    target 1 on reaching the subgoal, gamma max Q(s') inside the set (not terminated), else 0; 10
    passes over the log. The policy row at s is greedy in Q(s,.) (ties split), leaving out the
    actions whose outcomes at s mostly stayed when another mostly moved and has a positive value.
    Returns the Q tables (option, state, action) and, per option, the expected policy rows of the
    states learned from."""
    first = num_actions
    subgoals = [options[k].subgoal for k in range(first, len(options))]
    masks = [options[k].initiation_mask for k in range(first, len(options))]
    q = np.zeros((len(subgoals), num_states, num_actions))
    stayed = np.zeros((num_states, num_actions), dtype=int)
    moved = np.zeros((num_states, num_actions), dtype=int)
    rows = zip(log["state"].tolist(), log["action"].tolist(), log["next_state"].tolist(), log["terminated"].tolist())
    transitions = list(rows)
    learned = [set() for _ in subgoals]
    for _ in range(passes):
        for s, a, s2, terminated in transitions:
            (stayed if s2 == s else moved)[s, a] += 1
            for i, g in enumerate(subgoals):
                if not masks[i][s]:
                    continue
                if s2 == g:
                    target = 1.0
                elif not terminated and masks[i][s2]:
                    target = discount * q[i, s2].max()
                else:
                    target = 0.0
                q[i, s, a] += learning_rate * (target - q[i, s, a])
                learned[i].add(s)
    policy = []
    for i in range(len(subgoals)):
        expected = {}
        for s in learned[i]:
            row = q[i, s]
            progress = bool(np.any((moved[s] > stayed[s]) & (row > 0.0)))
            candidates = np.where((stayed[s] >= moved[s]) & (stayed[s] > 0), -1.0, row) if progress else row
            greedy = candidates >= candidates.max()
            expected[s] = greedy / greedy.sum()
        policy.append(expected)
    return q, policy


def test_nearest_construction_and_learned_policies():
    log = subgoal.record_sarsa_experience("four-rooms", slip=0.0, episodes=10, seed=1)
    graph = subgoal.TransitionGraph(104)
    graph.add_batch(log["state"], log["next_state"])
    env = subgoal.make("four-rooms", slip=0.0)
    options, info = subgoal.build_options(subgoal.oracle_subgoals(env), graph, env.grid_map.goal, 4,
                                          initiation="nearest", nearest_k=10)
    for k in range(4, len(options)):
        assert len(options[k].initiation_set) <= 10
    values = subgoal.learn_option_policies(options, log["state"], log["action"], log["reward"], log["next_state"],
                                           log["terminated"], log["truncated"])
    assert isinstance(values, subgoal.OptionPolicyValues)
    # The values and the greedy policies against the same pseudo-reward Q-learning written out here.
    q, policy = _reference_option_learning(options, log, env.num_states, 4)
    assert q.any()
    for i, k in enumerate(range(4, len(options))):
        got = np.array([[values.q(k, s, a) for a in range(4)] for s in range(env.num_states)])
        assert np.allclose(got, q[i], rtol=0.0, atol=1e-12)
        for s, expected in policy[i].items():
            assert np.allclose(options[k].policy_table[s], expected, rtol=0.0, atol=1e-12)
    with pytest.raises(ValueError, match="initiation"):
        subgoal.build_options([1], graph, 0, 4, initiation="everywhere")


def test_json_round_trip(four_rooms, tmp_path):
    env, options, _ = four_rooms
    path = str(tmp_path / "options.json")
    options.save(path, env)
    back = subgoal.OptionSet.load(path, env)
    assert back.to_json(env) == options.to_json(env)
    for k in range(4, len(options)):
        assert np.array_equal(back[k].initiation_set, options[k].initiation_set)
        assert np.array_equal(back[k].termination_probabilities, options[k].termination_probabilities)
    with pytest.raises(ValueError):
        subgoal.OptionSet.from_json("{\"version\": 1")
    with pytest.raises(ValueError):
        subgoal.OptionSet.load(path, subgoal.GridMap.builtin("two-rooms"))


def test_wrapper_runs_an_option_to_termination(four_rooms):
    env, options, _ = four_rooms
    wrapped = subgoal.OptionsWrapper(subgoal.make("four-rooms", slip=0.0), options, discount=0.9, seed=1)
    assert wrapped.action_space.n == len(options)
    obs, _ = wrapped.reset(seed=0)
    mask = wrapped.action_mask()
    k = next(i for i in range(4, len(options)) if mask[i])
    obs2, reward, terminated, truncated, info = wrapped.step(k)
    d = info["duration"]
    assert info["ended_by"] == "option_terminated" and obs2 == options[k].subgoal
    # Deterministic moves, no walls on a planned path: every step costs -1.
    assert reward == pytest.approx(sum(-1.0 * 0.9 ** i for i in range(d)))
    # The same as the library's execute_option on the same model and draws.
    assert d == subgoal.execute_option(env, options[k], obs, subgoal.Rng(0), 0.9, 1000)[2]
    obs3, r, *_ , info = wrapped.step(2)
    assert info["duration"] == 1 and info["ended_by"] == "primitive"
    blocked = [i for i in range(4, len(options)) if not wrapped.action_mask()[i]]
    if blocked:
        with pytest.raises(ValueError, match="cannot start"):
            wrapped.step(blocked[0])
    with pytest.raises(IndexError):
        wrapped.step(len(options))


@pytest.mark.parametrize("kind", subgoal.learner_names())
def test_library_learners_learn_four_rooms_with_options(four_rooms, kind):
    env, options, _ = four_rooms
    learner = subgoal.OptionLearner(options, kind=kind, learn_option_policies=False)
    run_env = subgoal.OptionsWrapper(subgoal.make("four-rooms", slip=0.0, max_episode_steps=500), options)
    rng = subgoal.Rng(3)
    steps = [subgoal.run_episode(run_env, learner, rng)[0] for _ in range(40)]
    assert learner.episode == 40
    assert learner.q_table().shape == (env.num_states, len(options))
    assert np.mean(steps[-10:]) < np.mean(steps[:10])
    assert learner.option_starts[4:].sum() > 0
    with pytest.raises(IndexError):
        learner.begin_episode(-3)
    with pytest.raises(ValueError, match="learner"):
        subgoal.OptionLearner(options, kind="td-lambda")


def test_custom_option_validation():
    with pytest.raises(ValueError):
        subgoal.Option("bad", [0], np.zeros(3), np.full((3, 2), 0.7))
    o = subgoal.Option("ok", [0, 1], np.array([0.0, 0.0, 1.0]), np.full((3, 2), 0.5), subgoal=2)
    assert o.can_start(1) and not o.can_start(2) and o.termination(2) == 1.0
    with pytest.raises(TypeError):
        subgoal.Option("bad", [0], np.zeros(3), np.full((3, 2), "x"))


class _Log:
    """An observer that records every step as the columns of a transition log."""

    def __init__(self):
        self.episode, self.rows = -1, []

    def begin_episode(self, s):
        self.episode += 1

    def observe(self, s, a, r, s2, terminated, truncated, next_action):
        self.rows.append((self.episode, s, a, r, s2, terminated, truncated, next_action))

    def columns(self):
        c = list(zip(*self.rows))
        return (np.array(c[0], np.int64), np.array(c[1], np.int64), np.array(c[2], np.int64),
                np.array(c[3], np.float64), np.array(c[4], np.int64), np.array(c[5], bool), np.array(c[6], bool),
                np.array(c[7], np.int64))


def test_a_source_is_a_run_episode_observer():
    # run_episode begins and ends each episode on its observers, so a Source fed live matches the
    # same Source fed the recorded log in one batch: the same subgoals and scores, bit for bit.
    env = subgoal.make("two-rooms", slip=0.1)
    graph = subgoal.TransitionGraph.from_model(env)
    options, _ = subgoal.build_options([], graph, env.grid_map.goal, env.num_actions)
    learner = subgoal.OptionLearner(options, kind="intra-option-q", learn_option_policies=False)
    live = subgoal.Source("free-energy", env.grid_map, seed=1)
    log = _Log()
    rng = subgoal.Rng(7)
    env.use_rng(rng)  # one stream for the env's slips and the learner's choices
    for _ in range(30):
        subgoal.run_episode(env, learner, rng, max_steps=200, observers=[live, log])
    assert not live.in_episode and live.episodes == 30
    batch = subgoal.Source("free-energy", env.grid_map, seed=1)
    batch.observe_batch(*log.columns())
    assert np.array_equal(live.subgoals(), batch.subgoals())
    assert np.array_equal(live.scores(), batch.scores())
    assert len(live.subgoals()) > 0


def test_build_options_takes_a_goal_set_or_none(four_rooms):
    env = four_rooms[0]
    graph = subgoal.TransitionGraph.from_model(env)
    hallways = [int(s) for s in subgoal.oracle_subgoals(env)]
    goals = hallways[:2]  # two "goal" states: both skipped by the goal-excluding construction
    _, info = subgoal.build_options(hallways, graph, goals, 4, construction="goal-excluding")
    assert sorted(info["skipped_goal"].tolist()) == sorted(goals)
    assert sorted(info["built"].tolist()) == sorted(hallways[2:])
    opts, _ = subgoal.build_options(hallways, graph, goals, 4, construction="goal-excluding")
    for o in (opts[i] for i in range(4, len(opts))):
        assert not set(goals) & set(o.initiation_set.tolist())  # no goal state can start an option
    # None: a goal not known yet excludes nothing; one id is the same as a list of one.
    _, none_info = subgoal.build_options(hallways, graph, None, 4, construction="goal-excluding")
    assert none_info["built"].tolist() == sorted(hallways) and len(none_info["skipped_goal"]) == 0
    one, _ = subgoal.build_options(hallways, graph, goals[0], 4, construction="goal-excluding")
    listed, _ = subgoal.build_options(hallways, graph, [goals[0]], 4, construction="goal-excluding")
    assert [o.initiation_set.tolist() for o in one] == [o.initiation_set.tolist() for o in listed]
    # The default construction ignores the goal: every hallway gets its option.
    _, default_info = subgoal.build_options(hallways, graph, goals, 4)
    assert default_info["built"].tolist() == sorted(hallways)
    with pytest.raises((IndexError, ValueError)):
        subgoal.build_options(hallways, graph, [0, env.num_states], 4)
    with pytest.raises(ValueError, match="construction"):
        subgoal.build_options(hallways, graph, None, 4, construction="nope")


def test_caller_q_is_the_table_after_the_update_for_the_step():
    # q='caller' means: with each step pass your Q table *after* your update for that step (and at
    # begin_episode the table the episode starts with), as the library's own loop does (learn, then
    # the sources observe). Fed the replayed SARSA's own table that way, a caller-mode source is
    # the q='sarsa' source bit for bit; fed the table from before each update, it is not.
    env = subgoal.make("two-rooms", slip=0.1)
    graph = subgoal.TransitionGraph.from_model(env)
    options, _ = subgoal.build_options([], graph, None, env.num_actions)
    learner = subgoal.OptionLearner(options, kind="intra-option-q", learn_option_policies=False)
    log = _Log()
    rng = subgoal.Rng(11)
    env.use_rng(rng)
    for _ in range(25):
        subgoal.run_episode(env, learner, rng, max_steps=200, observers=[log])
    own = subgoal.Source("free-energy", env.grid_map, seed=1)
    after = subgoal.Source("free-energy", env.grid_map, seed=1, q="caller")
    before = subgoal.Source("free-energy", env.grid_map, seed=1, q="caller")
    episode = -1
    for e, s, a, r, s2, term, trunc, a2 in log.rows:
        if e != episode:
            if episode >= 0:
                for src in (own, after, before):
                    src.end_episode()
            episode = e
            own.begin_episode(s)
            after.begin_episode(s, q=own.q_table())
            before.begin_episode(s, q=own.q_table())
        q_before = own.q_table().copy()
        own.observe(s, a, r, s2, term, trunc, next_action=a2)  # the replayed SARSA learns this step now
        after.observe(s, a, r, s2, term, trunc, next_action=a2, q=own.q_table())
        before.observe(s, a, r, s2, term, trunc, next_action=a2, q=q_before)
    for src in (own, after, before):
        src.end_episode()
    assert np.array_equal(after.scores(), own.scores()) and np.array_equal(after.subgoals(), own.subgoals())
    assert not np.array_equal(before.scores(), own.scores())
