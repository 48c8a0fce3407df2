#!/usr/bin/env python3
"""Plots sliding_particle CSVs (t,s,s_analytic,v,omega): numerical s(t) as markers, the
analytical solution as a line of the same colour, like Figs. 6 and 7 of the seed paper.

usage: plot_sliding.py OUT.png TITLE LABEL FILE.csv [LABEL FILE.csv ...]
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    t, s, sa = [], [], []
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            t.append(float(row["t"]))
            s.append(float(row["s"]))
            sa.append(float(row["s_analytic"]))
    return t, s, sa


def main(argv):
    if len(argv) < 5 or len(argv) % 2 == 0:
        print(__doc__, file=sys.stderr)
        return 2
    out, title, rest = argv[1], argv[2], argv[3:]
    curves = list(zip(rest[0::2], rest[1::2]))
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for i, (label, path) in enumerate(curves):
        t, s, sa = read(path)
        colour = f"C{i}"
        step = max(1, len(t) // 20)
        ax.plot(t, sa, color=colour, lw=1.2, label=f"{label} analytical")
        ax.plot(t[::step], s[::step], "o", color=colour, ms=4, mfc="none",
                label=f"{label} numerical")
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("sliding distance s (m)")
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
