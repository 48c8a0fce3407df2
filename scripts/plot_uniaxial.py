#!/usr/bin/python3
"""Figures of the uniaxial compression example (examples/paper/uniaxial_compression).

  plot_uniaxial.py curve CSV PNG [--ucs PA] [--label TEXT] [--more CSV:LABEL ...]
      stress-strain curve(s) from the example's CSV (axial_strain,axial_stress), with the
      analytical peak 2c tan(45 + phi/2) as a dashed line.
  plot_uniaxial.py band PNG VTU[:TITLE] [VTU[:TITLE] ...] [--field shear_plastic_strain]
                       [--vmax V]
      maps of an element field of 2D frames side by side (needs meshio), e.g. where plastic
      strain localises. The colour scale stops at --vmax (default: the ultimate shear plastic
      strain of the paper, 0.01), so the band shows instead of the few most strained elements.
"""
import argparse
import csv

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_curve(path):
    strain, stress = [], []
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            strain.append(float(row["axial_strain"]))
            stress.append(float(row["axial_stress"]))
    return strain, stress


def curve(args):
    fig, ax = plt.subplots(figsize=(6, 4.2))
    runs = [(args.csv, args.label)] + [tuple(m.split(":", 1)) for m in args.more]
    for path, label in runs:
        strain, stress = read_curve(path)
        ax.plot([100 * e for e in strain], [s / 1e6 for s in stress], lw=1.6, label=label)
    if args.ucs:
        ax.axhline(args.ucs / 1e6, color="k", ls="--", lw=1,
                   label=f"analytical UCS = {args.ucs / 1e6:.2f} MPa")
    ax.set_xlabel("axial strain [%]")
    ax.set_ylabel("axial stress [MPa]")
    ax.set_ylim(bottom=0)
    ax.set_xlim(left=0)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(args.png, dpi=130)


def band(args):
    import matplotlib.tri as mtri
    import meshio
    import numpy as np

    frames = [f.split(":", 1) if ":" in f else (f, "") for f in args.frames]
    fig, axes = plt.subplots(1, len(frames), figsize=(3.0 * len(frames) + 1.2, 5.2), squeeze=False)
    art = None
    for ax, (path, title) in zip(axes[0], frames):
        mesh = meshio.read(path)
        tris = np.concatenate([b.data for b in mesh.cells if b.type == "triangle"])
        values = np.concatenate([np.asarray(v, dtype=float).reshape(len(v), -1)[:, 0]
                                 for v in mesh.cell_data[args.field]])
        pts = np.asarray(mesh.points, dtype=float)
        t = mtri.Triangulation(pts[:, 0], pts[:, 1], tris)
        art = ax.tripcolor(t, facecolors=values, cmap="inferno", vmin=0.0, vmax=args.vmax,
                           edgecolors="none")
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        if title:
            ax.set_title(title, fontsize=9)
    axes[0][0].set_ylabel("y [m]")
    fig.colorbar(art, ax=list(axes[0]), label=args.field.replace("_", " "), shrink=0.8)
    fig.savefig(args.png, dpi=130, bbox_inches="tight")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    sub = p.add_subparsers(dest="what", required=True)
    c = sub.add_parser("curve")
    c.add_argument("csv")
    c.add_argument("png")
    c.add_argument("--ucs", type=float, default=None)
    c.add_argument("--label", default="bpcm")
    c.add_argument("--more", nargs="*", default=[])
    b = sub.add_parser("band")
    b.add_argument("png")
    b.add_argument("frames", nargs="+")
    b.add_argument("--field", default="shear_plastic_strain")
    b.add_argument("--vmax", type=float, default=0.01)
    args = p.parse_args()
    curve(args) if args.what == "curve" else band(args)


if __name__ == "__main__":
    main()
