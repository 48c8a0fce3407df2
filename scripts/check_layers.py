#!/usr/bin/env python3
"""Checks that no header of include/bpcm includes a header of a higher layer.

The layers, lowest first (docs/architecture.md): a folder may include its own headers and those
of the folders on lower lines, never those of its own line or above.

    core
    geometry, mesh, cgal
    law
    detect, block
    particle
    couple
    solve
    io
    mpi
    observe

A module header (include/bpcm/<folder>.hpp) sits on its folder's line, the umbrella
bpcm/bpcm.hpp above them all. Usage: check_layers.py [include dir]; prints every violation and
exits 1 if there is one.
"""

import pathlib
import re
import sys

LAYERS = [
    ["core"],
    ["geometry", "mesh", "cgal"],
    ["law"],
    ["detect", "block"],
    ["particle"],
    ["couple"],
    ["solve"],
    ["io"],
    ["mpi"],
    ["observe"],
]
RANK = {folder: rank for rank, line in enumerate(LAYERS) for folder in line}
TOP = len(LAYERS)  # the umbrella headers
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]bpcm/([^">]+)[">]')


def layer(path):
    """The folder and rank of a header given relative to include/bpcm."""
    parts = pathlib.PurePosixPath(path).parts
    folder = parts[0] if len(parts) > 1 else parts[0][: -len(".hpp")]
    return folder, RANK.get(folder, TOP)


def main():
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "include") / "bpcm"
    unknown = sorted(p.name for p in root.iterdir() if p.is_dir() and p.name not in RANK)
    if unknown:
        print("check_layers: folders not in a layer: " + ", ".join(unknown))
        return 1
    bad = []
    for header in sorted(root.rglob("*.hpp")):
        rel = header.relative_to(root).as_posix()
        folder, rank = layer(rel)
        for number, text in enumerate(header.read_text().splitlines(), 1):
            m = INCLUDE.match(text)
            if not m:
                continue
            target = m.group(1)
            to_folder, to_rank = layer(target)
            if to_folder == folder:
                continue  # within one folder, or a module header and its folder
            if to_rank >= rank:
                bad.append(f"bpcm/{rel}:{number}: includes bpcm/{target} "
                           f"({to_folder} is not below {folder})")
    for line in bad:
        print(line)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
