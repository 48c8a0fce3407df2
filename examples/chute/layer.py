#!/usr/bin/env python3
"""Writes a small chute layer as a LAMMPS data file (atom_style sphere), for the CTest entries
that run bpcm_chute on one rank and under mpirun: NX x NY x NZ spheres of diameter 1 on a
lattice of spacing 0.98 (in contact from the start), periodic in x and y, the bottom row frozen
(type 2), random velocities of up to 2 in each component (seeded, so the file is always the same).

Usage: layer.py OUT [NX NY NZ]
"""

import random
import sys


def main():
    out = sys.argv[1]
    nx, ny, nz = (int(v) for v in sys.argv[2:5]) if len(sys.argv) >= 5 else (16, 12, 6)
    a = 0.98
    rng = random.Random(5)
    atoms, velocities = [], []
    for k in range(nz):
        for j in range(ny):
            for i in range(nx):
                n = len(atoms) + 1
                x = a * i + 0.01 * rng.uniform(-1, 1)
                y = a * j + 0.01 * rng.uniform(-1, 1)
                atoms.append(f"{n} {2 if k == 0 else 1} 1 1.9099 {x:.12g} {y:.12g} {a * k + 0.5:.12g}")
                v = [0.0, 0.0, 0.0] if k == 0 else [2.0 * rng.uniform(-1, 1) for _ in range(3)]
                velocities.append(f"{n} {v[0]:.12g} {v[1]:.12g} {v[2]:.12g} 0 0 0")
    with open(out, "w") as f:
        f.write("chute layer for the bpcm_chute tests (examples/chute/layer.py)\n\n")
        f.write(f"{len(atoms)} atoms\n2 atom types\n\n")
        f.write(f"0 {nx * a:.12g} xlo xhi\n0 {ny * a:.12g} ylo yhi\n0 {nz * a + 2:.12g} zlo zhi\n\n")
        f.write("Atoms # sphere\n\n" + "\n".join(atoms) + "\n\n")
        f.write("Velocities\n\n" + "\n".join(velocities) + "\n")


if __name__ == "__main__":
    main()
