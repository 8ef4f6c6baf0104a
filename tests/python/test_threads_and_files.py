"""Python writes like the CLI (only new names and regular files are replaced, links are followed)
and a Source stays safe when threads overlap its calls (docs/python.md, "Threads" and "Files")."""
import os
import stat
import threading

import numpy as np
import pytest

import subgoal


@pytest.fixture(scope="module")
def log():
    return subgoal.record_sarsa_experience("two-rooms", episodes=12, seed=4)


@pytest.fixture(scope="module")
def options_and_env():
    env = subgoal.make("four-rooms", slip=0.0)
    graph = subgoal.TransitionGraph.from_model(env)
    options, _ = subgoal.build_options(subgoal.oracle_subgoals(env), graph, env.grid_map.goal, env.num_actions)
    return options, env


def savers(log, options_and_env):
    options, env = options_and_env
    return {
        "save_transitions": lambda path: subgoal.save_transitions(path, **log),
        "OptionSet.save": lambda path: options.save(path, env),
    }


@pytest.mark.parametrize("saver", ["save_transitions", "OptionSet.save"])
def test_a_fifo_or_a_folder_is_refused_and_left_as_it_was(saver, log, options_and_env, tmp_path):
    save = savers(log, options_and_env)[saver]
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    with pytest.raises(ValueError, match=r"it exists and is not a regular file \(a device, FIFO or socket\)"):
        save(str(fifo))
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    folder = tmp_path / "folder"
    folder.mkdir()
    with pytest.raises(ValueError, match=r"not a regular file \(a folder\)"):
        save(str(folder))
    assert folder.is_dir()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["folder", "pipe"]  # no temporary file left


@pytest.mark.parametrize("saver", ["save_transitions", "OptionSet.save"])
def test_a_device_node_is_refused_and_left_as_it_was(saver, log, options_and_env, tmp_path):
    # A character device with /dev/null's numbers, made in the test's own folder (root only): as
    # root the rename once replaced such a node by a regular CSV file.
    save = savers(log, options_and_env)[saver]
    node = tmp_path / "null"
    try:
        os.mknod(node, stat.S_IFCHR | 0o666, os.stat("/dev/null").st_rdev)
    except PermissionError:
        pytest.skip("making a device node needs root")
    with pytest.raises(ValueError, match=r"not a regular file \(a device, FIFO or socket\)"):
        save(str(node))
    assert stat.S_ISCHR(os.lstat(node).st_mode)


@pytest.mark.parametrize("saver", ["save_transitions", "OptionSet.save"])
def test_a_symlink_is_followed_and_stays_a_link(saver, log, options_and_env, tmp_path):
    save = savers(log, options_and_env)[saver]
    target = tmp_path / "real.txt"
    target.write_text("old")
    link = tmp_path / "link.txt"
    link.symlink_to(target)
    save(str(link))
    assert link.is_symlink() and os.readlink(link) == str(target)
    assert target.read_text() != "old"
    plain = tmp_path / "plain.txt"
    save(str(plain))
    assert target.read_bytes() == plain.read_bytes()


def test_reset_during_observe_batch_raises_or_waits_never_crashes(log):
    # A long batch (the same log 40 times over, one episode label per copy) keeps observe_batch busy
    # without the GIL; the main thread meanwhile calls reset, scores and subgoals.
    n = len(log["episode"])
    copies = 40
    big = {k: np.concatenate([v] * copies) for k, v in log.items()}
    episodes = log["episode"].max() + 1
    big["episode"] = np.concatenate([log["episode"] + c * episodes for c in range(copies)])
    refused = 0
    for _ in range(100):
        source = subgoal.Source("free-energy", "two-rooms", seed=4)
        errors = []

        def work():
            try:
                source.observe_batch(**big)
            except RuntimeError as e:  # only if the main thread's reset ran first and this overlapped it
                errors.append(e)

        worker = threading.Thread(target=work)
        worker.start()
        while worker.is_alive():
            try:
                source.reset()
                source.scores()
            except RuntimeError as e:
                assert "busy in observe_batch on another thread" in str(e)
                refused += 1
        worker.join()
        assert not errors
        assert source.subgoals().dtype.kind == "i"  # the source is usable afterwards
    assert refused > 0, "no call overlapped a batch: the test did not exercise the race"
    assert n * copies == len(big["state"])
