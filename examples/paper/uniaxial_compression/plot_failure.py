#!/usr/bin/python3
"""Failure pattern of a 2D uniaxial compression run: the remaining elements coloured by their
shear plastic strain and the particles that replaced failed elements.

    plot_failure.py DIR OUT.png [--title TEXT]

DIR holds final_elements.csv and final_particles.csv, written by
`uniaxial_compression --out DIR`.
"""
import argparse
import csv
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PatchCollection, PolyCollection  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402


def rows(path):
    with open(path, newline="") as f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("out")
    ap.add_argument("--title", default="")
    a = ap.parse_args()
    elements = rows(os.path.join(a.dir, "final_elements.csv"))
    particles = rows(os.path.join(a.dir, "final_particles.csv"))
    tris = [[(e[f"x{k}_x"], e[f"x{k}_y"]) for k in range(3)] for e in elements]
    kappa = [e["shear_plastic_strain"] for e in elements]
    fig, ax = plt.subplots(figsize=(4.2, 6.5))
    pc = PolyCollection(tris, array=kappa, cmap="viridis", edgecolors="none")
    ax.add_collection(pc)
    fig.colorbar(pc, ax=ax, label="shear plastic strain of elements", shrink=0.7)
    circles = [Circle((p["x"], p["y"]), p["radius"]) for p in particles]
    ax.add_collection(PatchCollection(circles, facecolor="#d62728", edgecolor="k", linewidth=0.2))
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(a.title or f"{len(elements)} elements left, {len(particles)} particles (red)",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(a.out, dpi=150)


if __name__ == "__main__":
    main()
