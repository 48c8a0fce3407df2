#!/usr/bin/python3
"""Plots an energy budget CSV written by bpcm::energy_budget (energy_row::write).

usage: plot_energy_budget.py budget.csv out.png [title]
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    d = np.genfromtxt(sys.argv[1], delimiter=",", names=True)
    t = d["time"] - d["time"][0]
    kinetic = d["kinetic_translation"] + d["kinetic_rotation"]
    potential_drop = d["potential"][0] - d["potential"]
    strain = d["strain"] - d["strain"][0]
    taken = -d["work_contacts"]
    fig, ax = plt.subplots(figsize=(7, 4.2))
    ax.plot(t, potential_drop, label="potential energy released", lw=2)
    ax.plot(t, kinetic - kinetic[0], label="kinetic energy gained")
    ax.plot(t, taken, label="taken by contacts (friction)")
    ax.plot(t, strain, label="strain energy change")
    if np.any(d["work_damping"]):
        ax.plot(t, -d["work_damping"], label="removed by damping")
    ax.plot(t, kinetic - kinetic[0] + taken + strain - d["work_damping"] - d["work_supports"],
            "k:", label="sum of the sinks")
    ax.plot(t, d["residual"], label="residual")
    ax.set_xlabel("time since the start of the budget [s]")
    ax.set_ylabel("energy [J per m]")
    if len(sys.argv) > 3:
        ax.set_title(sys.argv[3])
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=120)


if __name__ == "__main__":
    main()
