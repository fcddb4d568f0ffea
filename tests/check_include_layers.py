#!/usr/bin/env python3
"""The layers' dependencies go one way: a source file includes only headers of its own folder or
of folders below it in the pipeline, common -> meshes -> modal -> acoustics -> synthesis ->
validation -> cli (synthesis/nonlinear/ is part of synthesis). tests/ and benchmarks/ sit on top.

Usage: check_include_layers.py REPO_ROOT. Exit 0 when every include goes down or sideways;
exit 1 listing each include that goes up. Before checking the repository it checks itself on a
small tree with one upward include, so that it cannot pass by finding nothing."""
import os
import re
import sys
import tempfile

LAYERS = ["common", "meshes", "modal", "acoustics", "synthesis", "validation", "cli"]
RANK = {name: i for i, name in enumerate(LAYERS)}
INCLUDE = re.compile(r'^\s*#\s*include\s+"([a-z_]+)/[^"]+"', re.M)


def upward_includes(root):
    """(file, line number, included folder) for every include into a higher layer."""
    found = []
    for layer in LAYERS:
        top = os.path.join(root, layer)
        for dirpath, _, files in os.walk(top):
            for name in sorted(files):
                if not name.endswith((".h", ".cpp")):
                    continue
                path = os.path.join(dirpath, name)
                with open(path, encoding="utf-8") as f:
                    text = f.read()
                for m in INCLUDE.finditer(text):
                    target = m.group(1)
                    if target in RANK and RANK[target] > RANK[layer]:
                        line = text.count("\n", 0, m.start()) + 1
                        found.append((os.path.relpath(path, root), line, target))
    return found


def self_check():
    with tempfile.TemporaryDirectory() as tmp:
        for folder, text in [("modal", '#include "common/error.h"\n'),
                             ("synthesis", '#include "modal/x.h"\n#include "cli/cli.h"\n')]:
            os.makedirs(os.path.join(tmp, folder))
            with open(os.path.join(tmp, folder, "a.cpp"), "w") as f:
                f.write(text)
        found = upward_includes(tmp)
        if found != [(os.path.join("synthesis", "a.cpp"), 2, "cli")]:
            print("check_include_layers: the self-check found", found, "instead of synthesis/a.cpp:2 -> cli")
            return False
    return True


def main():
    if len(sys.argv) != 2:
        print("usage: check_include_layers.py REPO_ROOT")
        return 2
    if not self_check():
        return 1
    root = sys.argv[1]
    missing = [layer for layer in LAYERS if not os.path.isdir(os.path.join(root, layer))]
    if missing:
        print("check_include_layers: no folder", ", ".join(missing), "under", root)
        return 1
    found = upward_includes(root)
    for path, line, target in found:
        print(f"{path}:{line}: includes {target}/, a higher layer ({' -> '.join(LAYERS)})")
    if found:
        print(f"{len(found)} include(s) go up; move the shared code down, or the including code up")
        return 1
    print("every include goes down or sideways:", " -> ".join(LAYERS))
    return 0


if __name__ == "__main__":
    sys.exit(main())
