"""subgoal: subgoal (bottleneck) discovery and options for hierarchical RL.

A thin layer over the C++ library (the extension module ``subgoal._subgoal``) plus a small
pure-Python part (``subgoal.envs``): the Gymnasium-style options wrapper around any env, the
``Discrete`` space and the episode loop for Python envs. The tutorial is docs/python.md.
"""
from ._subgoal import (  # noqa: F401
    Error,
    GridMap,
    Option,
    OptionLearner,
    OptionPolicyValues,
    OptionSet,
    Rng,
    Source,
    TransitionGraph,
    __version__,
    benchmark_rooms,
    build_options,
    execute_option,
    fast_kernel_available,
    learn_option_policies,
    learner_names,
    load_option_file,
    load_options,
    load_transitions,
    oracle_subgoals,
    plan_option_policies,
    record_sarsa_experience,
    registered_sources,
    save_transitions,
)
from ._subgoal import _run_option_learner_cxx  # noqa: F401
from .envs import Discrete, GridEnv, HeadingEnv, OptionsWrapper, make, run_episode, run_option_episode  # noqa: F401

TRANSITION_COLUMNS = ("episode", "state", "action", "reward", "next_state", "terminated", "truncated")
"""The columns of a transition log, in the order Source.observe_batch takes them."""
