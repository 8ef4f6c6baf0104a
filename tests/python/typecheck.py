"""The module's typed stubs against mypy: the tutorial and the examples pass, a misuse fails.

Usage: typecheck.py PACKAGE_PARENT_DIR (the folder holding subgoal/ with _subgoal.pyi and py.typed).
Exit 77 (a CTest skip) when the build made no stubs (python3-mypy missing).
"""
import inspect
import os
import pathlib
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[2]
CHECKED = [ROOT / "docs" / "examples" / "python_tutorial.py", ROOT / "docs" / "examples" / "heading_rooms.py",
           ROOT / "apps" / "python" / "bench" / "bench_batch.py"]
MISUSE = '''import numpy as np
import subgoal
grid = subgoal.GridMap.builtin(3)
source = subgoal.Source("free-energy", grid)
source.observe_batch(episode=np.zeros(2, np.int64), state=["a", "b"])
count: str = subgoal.TransitionGraph(5).num_states
'''


def mypy(paths, package_dir):
    env = dict(os.environ, MYPYPATH=str(package_dir))
    return subprocess.run([sys.executable, "-m", "mypy", "--no-incremental", "--cache-dir", os.devnull,
                           "--show-error-codes", *map(str, paths)], env=env, capture_output=True, text=True)


def main() -> int:
    package_dir = pathlib.Path(sys.argv[1]).resolve()
    if not (package_dir / "subgoal" / "_subgoal.pyi").exists():
        print("SUBGOAL_SKIP: no typed stubs in this build (python3-mypy is needed for stubgen)")
        return 77
    assert (package_dir / "subgoal" / "py.typed").exists()
    ok = mypy(CHECKED, package_dir)
    print(ok.stdout, end="")
    assert ok.returncode == 0, "mypy rejects the tutorial or the examples"
    with tempfile.TemporaryDirectory() as work:
        bad = pathlib.Path(work) / "misuse.py"
        bad.write_text(MISUSE)
        result = mypy([bad], package_dir)
        print(result.stdout, end="")
        assert result.returncode == 1, "mypy accepted a misuse of the API"
        for line in (3, 5, 6):  # an int for a room name, a list of str for a state column, int as str
            assert f"misuse.py:{line}: error" in result.stdout, f"no error reported at line {line}"
    # help() shows numpy types, never pybind11's `handle`.
    sys.path.insert(0, str(package_dir))
    import subgoal._subgoal as ext

    for name, obj in inspect.getmembers(ext):
        for doc_owner in [obj, *(v for _, v in inspect.getmembers(obj) if inspect.isroutine(v))]:
            doc = getattr(doc_owner, "__doc__", None) or ""
            assert ": handle" not in doc, f"{name}: a parameter typed 'handle': {doc.splitlines()[0]}"
    print("typecheck: ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
