"""Fails when a function in apps/ is longer than 150 lines (docs/design.md, "The command layer").

Usage: check_function_length.py SOURCE_DIR [LIMIT]. A function is counted from the line that opens
its body (a line at column 0 ending in `{` with a parameter list, not a namespace, class, struct,
enum or union) to the brace that closes it, by brace depth; clang-format puts every function of
the tree in that shape, so the count is exact for this code.
"""
import pathlib
import re
import sys

OPENING = re.compile(r"^(\S.*)\{\s*$")
NOT_A_FUNCTION = re.compile(r"^(namespace|struct|class|enum|union|extern|template\s*<[^>]*>\s*(struct|class))")


def functions(path: pathlib.Path):
    lines = path.read_text().split("\n")
    i = 0
    while i < len(lines):
        line = lines[i]
        if OPENING.match(line) and not NOT_A_FUNCTION.match(line) and ("(" in line or (i > 0 and "(" in lines[i - 1])):
            depth, j = 0, i
            while j < len(lines):
                depth += lines[j].count("{") - lines[j].count("}")
                if depth <= 0 and j > i:
                    break
                j += 1
            yield i + 1, j - i + 1, line.strip()
            i = j
        i += 1


def main() -> int:
    root = pathlib.Path(sys.argv[1]) / "apps"
    limit = int(sys.argv[2]) if len(sys.argv) > 2 else 150
    found = sorted(((length, str(p.relative_to(root.parent)), start, head)
                    for p in sorted(root.rglob("*.[ch]pp")) for start, length, head in functions(p)), reverse=True)
    long = [f for f in found if f[0] > limit]
    for length, path, start, head in long:
        print(f"{path}:{start}: {length} lines (limit {limit}): {head[:80]}")
    print(f"{len(found)} functions in apps/, the longest {found[0][0]} lines ({found[0][1]}:{found[0][2]})")
    return 1 if long else 0


if __name__ == "__main__":
    sys.exit(main())
