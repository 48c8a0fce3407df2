#!/usr/bin/python3
"""Reads a bpcm .vtu frame with meshio (an independent VTK reader) and prints what it holds:
point and cell counts per cell type, and for each field its shape and the sum of its values.
Used by the tests to check that what bpcm writes is what a VTK reader reads back."""
import sys

import meshio
import numpy as np


def main(path):
    mesh = meshio.read(path)
    print(f"points {len(mesh.points)}")
    for block in mesh.cells:
        print(f"cells {block.type} {len(block.data)}")
    for name, values in mesh.point_data.items():
        values = np.asarray(values, dtype=float)
        print(f"point_field {name} {values.shape[1] if values.ndim > 1 else 1} {values.sum():.6g}")
    for name, blocks in mesh.cell_data.items():
        values = np.concatenate([np.asarray(b, dtype=float).reshape(len(b), -1) for b in blocks])
        print(f"cell_field {name} {values.shape[1]} {values.sum():.6g}")
    print(f"points_sum {np.asarray(mesh.points, dtype=float).sum():.6g}")


if __name__ == "__main__":
    main(sys.argv[1])
