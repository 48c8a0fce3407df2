#!/usr/bin/python3
"""s(t) of block_on_incline runs against the analytical a t²/2.

    plot_incline.py OUT.png LABEL=FILE.csv [LABEL=FILE.csv ...]

Each CSV has the columns t,s,s_analytic written by `block_on_incline --csv FILE`.
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    out = sys.argv[1]
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    analytic_drawn = False
    for spec in sys.argv[2:]:
        label, path = spec.rsplit("=", 1)
        with open(path, newline="") as f:
            rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]
        t = [r["t"] for r in rows]
        ax.plot(t, [r["s"] for r in rows], lw=1.6, label=label)
        if not analytic_drawn and max(r["s_analytic"] for r in rows) > 0:
            analytic_drawn = True  # the same curve for every sliding case
            ax.plot(t[::40], [r["s_analytic"] for r in rows][::40], "k.", ms=4,
                    label="a t²/2, a = g(sinθ − cosθ tanφj)")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("s, distance slid along the slope (m)")
    ax.set_title("block on a 30° incline, φj = 20°, by semi-springs", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=150)


if __name__ == "__main__":
    main()
