#!/usr/bin/python3
"""Throughput against particle count: the chute race of bench/peers/run_peers.sh (bpcm, LAMMPS,
LIGGGHTS on the same settled layers) and, optionally, bpcm's own DEM step benchmark
(bench/bpcm_bench_dem, Google Benchmark JSON) over N = 10^3 ... 10^6; 3D and 2D side by side.

usage: plot_throughput.py out.png --peers run_peers.log [--bench bench_dem.json]

run_peers.log is the script's standard output (its table lines "<size> <code> <psteps/s> ..."
and "size <tag>: N=<n> ..."); the JSON comes from
bpcm_bench_dem --benchmark_format=json --benchmark_out=bench_dem.json.
"""
import argparse
import json
import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

CODES = ["LAMMPS 1 rank", "LAMMPS 2 ranks", "LIGGGHTS 1 rank", "bpcm 1 thread", "bpcm 2 threads"]
STYLE = {
    "LAMMPS 1 rank": dict(color="tab:blue", marker="s", ls="--"),
    "LAMMPS 2 ranks": dict(color="tab:blue", marker="D", ls=":"),
    "LIGGGHTS 1 rank": dict(color="tab:green", marker="^", ls="--"),
    "bpcm 1 thread": dict(color="tab:red", marker="o", ls="-"),
    "bpcm 2 threads": dict(color="tab:red", marker="P", ls=":"),
}


def read_peers(path):
    """{dim: {code: [(n, rate), ...]}} from a run_peers.sh log."""
    rates, sizes = {}, {}
    for line in open(path):
        m = re.match(r"size (\S+): N=(\d+)", line)
        if m:
            sizes[m.group(1)] = int(m.group(2))
            continue
        for code in CODES:
            m = re.match(r"(\S+)\s+" + re.escape(code) + r"\s+([0-9.eE+]+)", line)
            if m:
                rates.setdefault(m.group(1), {})[code] = float(m.group(2))
    out = {2: {}, 3: {}}
    for tag, by_code in rates.items():
        if tag not in sizes:
            continue
        dim = 2 if tag.endswith("2") else 3
        for code, rate in by_code.items():
            out[dim].setdefault(code, []).append((sizes[tag], rate))
    return out


def read_bench(path):
    """{dim: [(n, rate), ...]} from bpcm_bench_dem's JSON."""
    out = {2: [], 3: []}
    for b in json.load(open(path))["benchmarks"]:
        m = re.match(r"dem_step<(\d)>", b["name"])
        if m and "particle_steps_per_s" in b:
            out[int(m.group(1))].append((b["particles"], b["particle_steps_per_s"]))
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out")
    parser.add_argument("--peers", required=True, action="append")
    parser.add_argument("--bench")
    args = parser.parse_args()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6))
    for ax, dim in zip(axes, (3, 2)):
        for k, log in enumerate(args.peers):
            peers = read_peers(log)[dim]
            for code in CODES:
                if code not in peers:
                    continue
                pts = sorted(peers[code])
                label = code + (f" (run {k + 1})" if len(args.peers) > 1 else "")
                ax.plot([p[0] for p in pts], [p[1] / 1e6 for p in pts], alpha=1 - 0.4 * k,
                        label=label if k == 0 or len(args.peers) > 1 else None, **STYLE[code])
        if args.bench:
            pts = sorted(read_bench(args.bench)[dim])
            if pts:
                ax.plot([p[0] for p in pts], [p[1] / 1e6 for p in pts], color="0.3", marker="x",
                        label="bpcm 1 thread, dense lattice benchmark")
        ax.set_xscale("log")
        ax.set_xlabel("particles N")
        ax.set_ylabel("million particle-steps per second")
        ax.set_title("spheres (3D)" if dim == 3 else "discs (2D)")
        ax.set_ylim(bottom=0)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
    fig.suptitle("chute problem, gran/hooke/history, same data and steps (bench/peers)")
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)


if __name__ == "__main__":
    main()
