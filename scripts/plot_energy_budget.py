#!/usr/bin/python3
"""Plots every term of an energy budget CSV (bpcm::energy_row::write) against time: where the
released potential energy went (kinetic, strain, contacts, plastic work of the blocks, damping,
replacement) and, below, the residual and the work-energy closure as fractions of the energy
scale. CSVs without the replacement columns (older budgets) plot them as zero.

usage: plot_energy_budget.py budget.csv out.png [title]
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def column(d, name):
    return d[name] if name in d.dtype.names else np.zeros(len(d))


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    d = np.genfromtxt(sys.argv[1], delimiter=",", names=True)
    t = d["time"] - d["time"][0]
    kinetic = d["kinetic_translation"] + d["kinetic_rotation"]
    released = d["potential"][0] - d["potential"]
    gained = kinetic - kinetic[0]
    strain = d["strain"] - d["strain"][0]
    preload = column(d, "preload")
    contacts = -d["work_contacts"] + preload  # springs now plus friction, bonds, dashpots
    plastic = d["block_dissipation"]
    damping = -d["work_damping"]
    supports = -d["work_supports"]
    # What the replacements took out of K + U + P beyond what they put into contact springs.
    handover = -(column(d, "replacement") + preload)
    step_change = -column(d, "step_change")
    viscous = -column(d, "work_viscous")  # the element viscosity's dissipation
    lumping = -column(d, "replacement_lumping")  # part of the handover: the lumped nodes' excess
    sinks = (gained + strain + contacts + plastic + damping + supports + handover + step_change +
             viscous)
    scale = max(np.max(np.abs(c)) for c in (released, kinetic, contacts, d["strain"]))

    # MJ for landslide scales, J for small test scenes.
    mj, unit = (1e-6, "MJ") if scale > 1e6 else (1.0, "J")
    fig, (ax, sx, bx) = plt.subplots(3, 1, figsize=(7.5, 8.5), sharex=True,
                                     gridspec_kw={"height_ratios": [3, 1.6, 1.3]})
    ax.plot(t, released * mj, lw=2.5, color="0.75", label="potential energy released")
    ax.plot(t, sinks * mj, "k:", lw=1.5, label="sum of all terms (both panels)")
    ax.plot(t, gained * mj, label="kinetic energy gained")
    ax.plot(t, contacts * mj, label="taken by contacts (friction, springs, bonds)")
    if np.any(damping):
        ax.plot(t, damping * mj, label="removed by damping")
    if np.any(supports):
        ax.plot(t, supports * mj, label="taken by supports")
    ax.set_ylabel(f"energy [{unit} per m]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    if len(sys.argv) > 3:
        ax.set_title(sys.argv[3])

    # The small terms on their own axis.
    sx.plot(t, plastic * mj, label="plastic work of the blocks")
    if np.any(viscous):
        sx.plot(t, viscous * mj, label="dissipated by the element viscosity")
    sx.plot(t, strain * mj, label="strain energy change")
    if np.any(handover):
        sx.plot(t, handover * mj, label="released by replacement, less the preload")
        sx.plot(t, preload * mj, "--", label="Eq. 30 preload put into contact springs")
        if np.any(lumping):
            sx.plot(t, lumping * mj, ":", label="of the handover: lumped kinetic energy")
    if np.any(step_change):
        sx.plot(t, step_change * mj, label="midpoint shift at time-step changes")
    sx.set_ylabel(f"energy [{unit} per m]")
    sx.grid(alpha=0.3)
    sx.legend(fontsize=8, loc="upper left")

    # Worst so far, as fractions of the scale (log axis; exact zeros drawn at the floor).
    floor = 1e-17
    bx.semilogy(t, np.maximum(np.maximum.accumulate(np.abs(d["residual"])) / scale, floor),
                label="|residual| (includes the blocks' plastic work)")
    bx.semilogy(t, np.maximum(np.maximum.accumulate(np.abs(d["residual"] + plastic)) / scale,
                              floor), label="|residual + plastic work| (work-energy closure)")
    bx.set_ylabel("worst so far / scale")
    bx.set_xlabel("time since the start of the budget [s]")
    bx.set_ylim(floor, 1)
    bx.grid(alpha=0.3, which="both")
    bx.legend(fontsize=8, loc="center right")
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)


if __name__ == "__main__":
    main()
