#!/usr/bin/env python3
"""The library's folders include one another in one direction only (docs/ARCHITECTURE.md):

  core -> particles, walls -> laws, neighbor -> parallel -> sim -> io, scene -> shear -> app

A file may include its own folder and the folders of lower levels; an include of the same level
(another folder) or a higher one is a layer broken, and so is a cycle. Headers that must not pull
in <mpi.h>, directly or through what they include, are listed in MPI_FREE. Prints each violation
with the file and line, exits 1 if there is any. Standard library only; run by ctest (layers).
"""
import os
import re
import sys

LEVEL = {
    "core": 0,
    "particles": 1, "walls": 1,
    "laws": 2, "neighbor": 2,
    "parallel": 3,
    "sim": 4,
    "io": 5, "scene": 5,
    "shear": 6,
    "app": 7,
}
# A scene is data: a tool that reads scenes needs no MPI.
MPI_FREE = ["scene/scene.hpp"]
INCLUDE = re.compile(r'\s*#\s*include\s*[<"]([^>"]+)[>"]')


def sources(root):
    for base in ("include/sable", "src"):
        for folder, _, files in os.walk(os.path.join(root, base)):
            for name in sorted(files):
                if name.endswith((".hpp", ".cpp")):
                    path = os.path.join(folder, name)
                    yield path, os.path.relpath(path, os.path.join(root, base))


def includes(path):
    with open(path, encoding="utf-8") as f:
        for number, line in enumerate(f, 1):
            m = INCLUDE.match(line)
            if m:
                yield number, m.group(1)


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    problems = []
    headers = {}
    for path, rel in sources(root):
        folder = rel.split(os.sep)[0]
        if folder not in LEVEL:
            problems.append(f"{path}: folder '{folder}' has no level in scripts/check_layers.py")
            continue
        found = list(includes(path))
        if rel.endswith(".hpp"):
            headers[rel] = found
        for number, target in found:
            if not target.startswith("sable/"):
                continue
            dest = target.split("/")[1]
            if dest == folder:
                continue
            if dest not in LEVEL:
                problems.append(f"{path}:{number}: includes {target}, a folder without a level")
            elif LEVEL[dest] >= LEVEL[folder]:
                problems.append(f"{path}:{number}: {folder} (level {LEVEL[folder]}) includes {target} "
                                f"({dest}, level {LEVEL[dest]}): a folder includes only lower levels")
    for header in MPI_FREE:
        seen, todo, chain = set(), [header], {header: [header]}
        while todo:
            h = todo.pop()
            if h in seen or h not in headers:
                continue
            seen.add(h)
            for _, target in headers[h]:
                if target == "mpi.h":
                    problems.append(f"include/sable/{header}: pulls in <mpi.h> through " + " -> ".join(chain[h]))
                elif target.startswith("sable/"):
                    nxt = target[len("sable/"):]
                    chain.setdefault(nxt, chain[h] + [nxt])
                    todo.append(nxt)
    for p in problems:
        print(p)
    if problems:
        print(f"check_layers: {len(problems)} problem(s)")
        return 1
    print(f"check_layers: {len(LEVEL)} folders in order, {len(MPI_FREE)} header(s) free of <mpi.h>")
    return 0


if __name__ == "__main__":
    sys.exit(main())
