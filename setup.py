"""setuptools glue for `pip install .`: the extension `subgoal._subgoal` is built by the project's
CMake build (target subgoal_python), and the package is what that build assembles in
<build>/apps/python/subgoal: the pure-Python files, the extension, the typed stubs and py.typed.

Which CMake build tree: $SUBGOAL_CMAKE_BUILD_DIR when set; else the checkout's `build/` when the
README's commands configured it (so an install after them only builds the module); else a fresh
Release tree under setuptools' temporary folder. The version is the project's (CMakeLists.txt).
"""
import os
import pathlib
import re
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = pathlib.Path(__file__).resolve().parent


def project_version() -> str:
    text = (ROOT / "CMakeLists.txt").read_text()
    match = re.search(r"project\(\s*subgoal\s+VERSION\s+([0-9][0-9.]*)", text)
    if not match:
        raise RuntimeError("CMakeLists.txt: no `project(subgoal VERSION x.y.z ...)`")
    return match.group(1)


def configured_tree():
    """The CMake build tree to reuse: $SUBGOAL_CMAKE_BUILD_DIR, else a configured `build/`, else None."""
    given = os.environ.get("SUBGOAL_CMAKE_BUILD_DIR")
    if given:
        return pathlib.Path(given).resolve()
    if (ROOT / "build" / "CMakeCache.txt").exists():
        return ROOT / "build"
    return None


# setuptools' own files (build/lib..., the egg-info) go inside the CMake tree when there is one.
SCRATCH = (configured_tree() or ROOT / "build") / "setuptools"
SCRATCH.mkdir(parents=True, exist_ok=True)


class CMakeBuild(build_ext):
    """Builds the module with CMake and copies the assembled package into the wheel's tree."""

    def build_extension(self, ext: Extension) -> None:
        tree = self._cmake_tree()
        jobs = str(os.cpu_count() or 1)
        subprocess.run(["cmake", "--build", str(tree), "-j", jobs, "--target", "subgoal_python_package"], check=True)
        package = tree / "apps" / "python" / "subgoal"
        destination = pathlib.Path(self.get_ext_fullpath(ext.name)).parent
        destination.mkdir(parents=True, exist_ok=True)
        for item in package.iterdir():
            if item.name == "__pycache__":
                continue
            target = destination / item.name
            if item.is_dir():
                shutil.copytree(item, target, dirs_exist_ok=True)
            else:
                shutil.copy2(item, target)

    def _cmake_tree(self) -> pathlib.Path:
        tree = configured_tree()
        if tree is not None:
            return tree
        tree = pathlib.Path(self.build_temp).resolve() / "cmake"
        subprocess.run(["cmake", "-S", str(ROOT), "-B", str(tree), "-DCMAKE_BUILD_TYPE=Release",
                        f"-DPython3_EXECUTABLE={sys.executable}", "-DSUBGOAL_BUILD_TESTS=OFF",
                        "-DSUBGOAL_BUILD_DOCS=OFF", "-DSUBGOAL_BUILD_BENCHMARKS=OFF", "-DSUBGOAL_INSTALL=OFF"],
                       check=True)
        return tree


setup(
    version=project_version(),
    packages=["subgoal"],
    package_dir={"subgoal": "apps/python/subgoal"},
    ext_modules=[Extension("subgoal._subgoal", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    options={"build": {"build_base": str(SCRATCH)}, "egg_info": {"egg_base": str(SCRATCH)}},
    zip_safe=False,
)
