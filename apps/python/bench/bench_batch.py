"""Batch detection from numpy arrays vs the same replay in C++, side by side in one process, and
the per-call overhead of step-by-step `observe` from Python. Not a test: run it by hand, e.g.
    PYTHONPATH=build/apps/python /usr/bin/python3 apps/python/bench/bench_batch.py
(Release build). Each figure is the median of --repeats repetitions."""
import argparse
import statistics
import time

import numpy as np

import subgoal
from subgoal import _subgoal


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--env", default="four-rooms")
    parser.add_argument("--episodes", type=int, default=200)
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--sources", default="free-energy,visit-frequency,betweenness")
    args = parser.parse_args()

    log = subgoal.record_sarsa_experience(args.env, episodes=args.episodes, seed=1)
    n = len(log["state"])
    columns = _subgoal._Columns(*(log[k] for k in subgoal.TRANSITION_COLUMNS), log["next_action"])
    print(f"{args.env}: {n} logged transitions in {args.episodes} episodes; median of {args.repeats} repeats")
    print(f"{'source':18s} {'C++ loop':>12s} {'Python batch':>14s} {'ratio':>7s}   (transitions per second)")
    for name in args.sources.split(","):
        cpp, py = [], []
        for _ in range(args.repeats):  # interleaved, so both see the same machine load
            cpp.extend(_subgoal._bench_replay(args.env, [name], columns, 1))
            t0 = time.perf_counter()
            source = subgoal.Source(name, args.env)
            source.observe_batch(**log)
            py.append(time.perf_counter() - t0)
        c, p = statistics.median(cpp), statistics.median(py)
        print(f"{name:18s} {n / c:12.3e} {n / p:14.3e} {c / p:7.3f}")

    # Per-call overhead of observe(): a source whose own work is small (visit counts), fed the same
    # rows from Python one call at a time, minus the C++ time per transition of the same replay.
    name = "visit-frequency"
    rows = list(zip(*(log[k].tolist() for k in ("state", "action", "reward", "next_state", "terminated",
                                                  "truncated", "next_action"))))
    episode = log["episode"].tolist()
    cpp = statistics.median(_subgoal._bench_replay(args.env, [name], columns, args.repeats)) / n
    calls = []
    for _ in range(args.repeats):
        source = subgoal.Source(name, args.env)
        observe, begin, end = source.observe, source.begin_episode, source.end_episode
        t0 = time.perf_counter()
        for i, (s, a, r, s2, term, trunc, na) in enumerate(rows):
            if i == 0 or episode[i] != episode[i - 1]:
                if i > 0:
                    end()
                begin(s)
            observe(s, a, r, s2, term, trunc, na)
        end()
        calls.append((time.perf_counter() - t0) / n)
    step = statistics.median(calls)
    print(f"observe() from Python ({name}): {step * 1e9:.0f} ns per call, of which the C++ work is "
          f"{cpp * 1e9:.0f} ns: overhead {(step - cpp) * 1e9:.0f} ns per call")


if __name__ == "__main__":
    main()
