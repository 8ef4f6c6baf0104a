"""`pip install .` into a fresh venv, then the module and the tutorial from there.

Usage: pip_install.py SOURCE_DIR CMAKE_BUILD_DIR WORK_DIR. The venv sees Debian's numpy
(--system-site-packages); pip builds offline (--no-build-isolation --no-index) with Debian's
setuptools, reusing CMAKE_BUILD_DIR (setup.py: SUBGOAL_CMAKE_BUILD_DIR). Then, with the venv's
python and nothing on PYTHONPATH: the package imports from the venv with its version, stubs and
py.typed, and docs/examples/python_tutorial.py prints its expected output. Also builds a wheel
with `python3 -m build --no-isolation --wheel` and checks what it holds.
"""
import os
import pathlib
import shutil
import subprocess
import sys
import zipfile


def run(*args, **kwargs):
    print("+", " ".join(str(a) for a in args), flush=True)
    return subprocess.run([str(a) for a in args], check=True, **kwargs)


def main() -> int:
    source, tree, work = (pathlib.Path(p).resolve() for p in sys.argv[1:4])
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    env = dict(os.environ, SUBGOAL_CMAKE_BUILD_DIR=str(tree))
    env.pop("PYTHONPATH", None)
    venv = work / "v"
    run("/usr/bin/python3", "-m", "venv", "--system-site-packages", venv)
    python = venv / "bin" / "python"
    run(python, "-m", "pip", "install", "--no-build-isolation", "--no-index", "--no-deps", "--quiet", source,
        env=env, cwd=work)
    probe = ("import os, subgoal; d = os.path.dirname(subgoal.__file__); "
             "print(subgoal.__version__, d, sorted(f for f in os.listdir(d) if f != '__pycache__'))")
    out = run(python, "-c", probe, env=env, cwd=work, capture_output=True, text=True).stdout
    print(out, end="")
    version, folder, files = out.split(" ", 2)
    assert folder.startswith(str(venv)), f"imported from {folder}, not from the venv"
    cmake = (source / "CMakeLists.txt").read_text()
    assert f"VERSION {version}" in cmake, f"version {version} is not the project's"
    for name in ("_subgoal.pyi", "py.typed", "envs.py", "__init__.py"):
        assert name in files, f"{name} is not installed: {files}"
    tutorial = source / "docs" / "examples" / "python_tutorial.py"
    expected = (source / "docs" / "examples" / "python_tutorial.expected").read_text()
    (work / "tutorial").mkdir()
    actual = run(python, tutorial, env=env, cwd=work / "tutorial", capture_output=True, text=True).stdout
    assert actual == expected, "the tutorial's output differs from python_tutorial.expected:\n" + actual
    # A wheel, as `python3 -m build` makes it (offline, Debian's python3-build).
    run("/usr/bin/python3", "-m", "build", "--no-isolation", "--wheel", "--outdir", work / "dist", source, env=env,
        cwd=work, capture_output=True)
    wheels = list((work / "dist").glob("subgoal-*.whl"))
    assert len(wheels) == 1, wheels
    names = zipfile.ZipFile(wheels[0]).namelist()
    for name in ("subgoal/_subgoal.pyi", "subgoal/py.typed", "subgoal/envs.py"):
        assert name in names, f"{name} is not in the wheel: {names}"
    assert any(n.startswith("subgoal/_subgoal.cpython-") for n in names), names
    print(f"pip install: ok ({wheels[0].name})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
