"""Writes subgoal/_subgoal.pyi, the typed stub of the extension, with mypy's stubgen.

Usage: python3 make_stubs.py BUILD_PYTHON_DIR (the folder holding the assembled package subgoal/).

stubgen (Debian 12: mypy 1.0) reads the signatures pybind11 writes first in each docstring. Four
things it gets wrong are put right here, from the same docstrings, so that mypy accepts the stub:
static methods and signatures with a keyword-only marker or **kwargs come out as
`(*args, **kwargs) -> Any`; pybind11 names array results `numpy.ndarray[dtype]`, which is
`numpy.typing.NDArray[dtype]` to numpy's typing; `__eq__` must take `object`; and the module's
`__version__` is left out.
"""
import importlib
import pathlib
import re
import sys
import tempfile

UNPARSED = re.compile(r"^(?P<indent>\s*)def (?P<name>\w+)\((?:self, )?\*args, \*\*kwargs\) -> Any: \.\.\.$")


def signature_from_doc(obj, name: str, is_method: bool):
    """`(params) -> result` of the docstring's first line, as stub text; None when overloaded."""
    doc = (getattr(obj, "__doc__", None) or "").strip().splitlines()
    if not doc or not doc[0].startswith(name + "("):
        return None
    line = doc[0][len(name):]
    line = line.replace("subgoal._subgoal.", "")
    line = re.sub(r"self: \w+", "self", line)
    line = re.sub(r"=\s*(None|True|False|-?[0-9.e+-]+|'[^']*'|\"[^\"]*\")", "= ...", line)
    if is_method and not line.startswith("(self"):
        return None
    return line


def fix(text: str, module) -> str:
    text = re.sub(r"numpy\.ndarray\[", "numpy.typing.NDArray[", text)
    text = text.replace("NDArray[bool]", "NDArray[numpy.bool_]")
    text = re.sub(r"def __eq__\(self, \w+: \w+\)", "def __eq__(self, other: object)", text)
    # A class with __eq__ is unhashable; typeshed writes it the same way.
    text = text.replace("__hash__: ClassVar[None] = ...", "__hash__: ClassVar[None] = ...  # type: ignore[assignment]")
    out, klass = [], None
    for line in text.splitlines():
        match_class = re.match(r"^class (\w+)", line)
        if match_class:
            klass = getattr(module, match_class.group(1), None)
        elif line and not line.startswith(" "):
            klass = None
        m = UNPARSED.match(line)
        if m:
            name, indent = m.group("name"), m.group("indent")
            owner = klass if indent else module
            raw = owner.__dict__.get(name) if owner is not None else None
            if raw is not None:
                static = isinstance(raw, staticmethod)
                target = raw.__func__ if static else raw
                signature = signature_from_doc(target, name, is_method=bool(indent) and not static)
                if signature:
                    if static:
                        out.append(f"{indent}@staticmethod")
                    out.append(f"{indent}def {name}{signature}: ...")
                    continue
        out.append(line)
    text = "\n".join(out) + "\n"
    if "__version__" not in text:
        text = text.replace("\nclass ", "\n__version__: str\n\nclass ", 1)
    header = []
    if "typing.Any" in text and "import typing\n" not in text:
        header.append("import typing")
    if "numpy.typing" in text and "import numpy.typing" not in text:
        header.append("import numpy.typing")
    if "import numpy\n" not in text:
        header.append("import numpy")
    return "\n".join(header) + ("\n" if header else "") + text


def main() -> int:
    root = pathlib.Path(sys.argv[1]).resolve()
    sys.path.insert(0, str(root))
    from mypy.stubgen import main as stubgen  # Debian's mypy is compiled: no `python3 -m mypy.stubgen`

    with tempfile.TemporaryDirectory() as out:
        stubgen(["--quiet", "-m", "subgoal._subgoal", "-o", out])
        text = (pathlib.Path(out) / "subgoal" / "_subgoal.pyi").read_text()
    module = importlib.import_module("subgoal._subgoal")
    (root / "subgoal" / "_subgoal.pyi").write_text(fix(text, module))
    return 0


if __name__ == "__main__":
    sys.exit(main())
