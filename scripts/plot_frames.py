#!/usr/bin/python3
"""Renders the VTK frames of a landslide run to PNG and plots its monitors.

    plot_frames.py DIR --prefix NAME [--max-frames N] [--range XMIN XMAX YMIN YMAX]

Reads DIR/NAME_blocks_*.vtu and DIR/NAME_particles_*.vtu (written by bpcm::model_frames) with
meshio and draws each frame as blocks (filled triangles; in 3D the triangle faces seen from +z)
and particles (discs) coloured by displacement magnitude, on one colour scale for the whole run,
into DIR/png/NAME_NNNNN.png. The monitors DIR/points.csv (P1..Pn: displacement and speed against
time, like the paper's Fig. 11) and DIR/globals.csv (kinetic energy, particles, broken bonds) go
to DIR/png/NAME_points.png and DIR/png/NAME_globals.png."""
import argparse
import csv
import glob
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import meshio  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import EllipseCollection, PolyCollection  # noqa: E402


def read(path):
    """meshio.read, or None for a frame without points (meshio cannot read an empty piece)."""
    with open(path, "rb") as f:
        head = f.read(2048)
    if b'NumberOfPoints="0"' in head:
        return None
    return meshio.read(path)


def frame_files(folder, prefix, part):
    return sorted(glob.glob(os.path.join(folder, f"{prefix}_{part}_*.vtu")))


def cells_of(mesh, kind):
    for block in mesh.cells:
        if block.type == kind:
            return block.data
    return np.zeros((0, 3 if kind == "triangle" else 4), dtype=int)


def block_polygons(mesh):
    """Live triangles (2D) or the faces of live tetrahedra projected on x-y (3D side view),
    with the mean displacement magnitude of their nodes."""
    alive = np.concatenate([np.asarray(a).ravel() for a in mesh.cell_data.get("alive", [])])
    disp = np.linalg.norm(np.asarray(mesh.point_data["displacement"]), axis=1)
    xy = np.asarray(mesh.points)[:, :2]
    tri = cells_of(mesh, "triangle")
    if len(tri) == 0:
        tets = cells_of(mesh, "tetra")
        keep = tets[alive[: len(tets)] > 0.5] if len(alive) else tets
        tri = np.concatenate([keep[:, [0, 1, 2]], keep[:, [0, 1, 3]], keep[:, [0, 2, 3]],
                              keep[:, [1, 2, 3]]]) if len(keep) else np.zeros((0, 3), int)
    else:
        tri = tri[alive > 0.5] if len(alive) else tri
    return xy[tri], disp[tri].mean(axis=1) if len(tri) else np.zeros(0)


def draw(ax, blocks, particles, vmax, limits):
    cmap = plt.get_cmap("viridis")
    norm = matplotlib.colors.Normalize(0.0, vmax)
    polys, colours = block_polygons(blocks)
    if len(polys):
        ax.add_collection(PolyCollection(polys, facecolors=cmap(norm(colours)),
                                         edgecolors="k", linewidths=0.15))
    if particles is not None and len(particles.points):
        xy = np.asarray(particles.points)[:, :2]
        r = np.asarray(particles.point_data["radius"]).ravel()
        d = np.linalg.norm(np.asarray(particles.point_data["displacement"]), axis=1)
        ax.add_collection(EllipseCollection(2 * r, 2 * r, np.zeros_like(r), units="xy",
                                            offsets=xy, offset_transform=ax.transData,
                                            facecolors=cmap(norm(d)), edgecolors="none"))
    ax.set_xlim(limits[0], limits[1])
    ax.set_ylim(limits[2], limits[3])
    ax.set_aspect("equal")
    return matplotlib.cm.ScalarMappable(norm=norm, cmap=cmap)


def read_series(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]} if rows else {}


def plot_points(folder, prefix, out):
    data = read_series(os.path.join(folder, "points.csv"))
    if not data:
        return
    labels = sorted({k.split("_")[0] for k in data if k != "time"})
    dim = 3 if any(k.endswith("_uz") for k in data) else 2
    axes = "xyz"[:dim]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    for label in labels:
        u = np.sqrt(sum(data[f"{label}_u{c}"] ** 2 for c in axes))
        v = np.sqrt(sum(data[f"{label}_v{c}"] ** 2 for c in axes))
        a1.plot(data["time"], u, label=label)
        a2.plot(data["time"], v, label=label)
    a1.set_xlabel("time (s)")
    a1.set_ylabel("displacement (m)")
    a2.set_xlabel("time (s)")
    a2.set_ylabel("speed (m/s)")
    for a in (a1, a2):
        a.grid(alpha=0.3)
        a.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, f"{prefix}_points.png"), dpi=120)
    plt.close(fig)


def plot_globals(folder, prefix, out):
    data = read_series(os.path.join(folder, "globals.csv"))
    if not data:
        return
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6))
    for ax, key, label in zip(axes, ["kinetic_energy", "particles", "broken_bonds"],
                              ["kinetic energy (J per m in 2D)", "particles", "broken bonds"]):
        ax.plot(data["time"], data[key])
        ax.set_xlabel("time (s)")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, f"{prefix}_globals.png"), dpi=120)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("folder")
    parser.add_argument("--prefix", required=True)
    parser.add_argument("--max-frames", type=int, default=12)
    parser.add_argument("--range", type=float, nargs=4, default=None)
    args = parser.parse_args()
    blocks = frame_files(args.folder, args.prefix, "blocks")
    particles = frame_files(args.folder, args.prefix, "particles")
    if not blocks:
        raise SystemExit(f"plot_frames: no {args.prefix}_blocks_*.vtu in {args.folder}")
    out = os.path.join(args.folder, "png")
    os.makedirs(out, exist_ok=True)
    step = max(1, int(np.ceil((len(blocks) - 1) / max(args.max_frames - 1, 1))))
    chosen = sorted(set(list(range(0, len(blocks), step)) + [len(blocks) - 1]))
    last_b = meshio.read(blocks[-1])
    last_p = read(particles[-1]) if particles else None
    vmax = max(1e-9, np.linalg.norm(np.asarray(last_b.point_data["displacement"]), axis=1).max())
    if last_p is not None and len(last_p.points):
        vmax = max(vmax, np.linalg.norm(np.asarray(last_p.point_data["displacement"]), axis=1).max())
    limits = args.range
    if limits is None:
        pts = np.asarray(last_b.points)[:, :2]
        first_p = read(particles[0]) if particles else None
        # The blocks (bed included) and the initial particles: a particle that leaves the scene
        # (falls off the end of a run-out) does not shrink the picture.
        sets = [pts] + [np.asarray(p.points)[:, :2] for p in (first_p,)
                        if p is not None and len(p.points)]
        allp = np.concatenate(sets)
        lo, hi = allp.min(axis=0), allp.max(axis=0)
        pad = 0.02 * (hi - lo).max()
        limits = [lo[0] - pad, hi[0] + pad, lo[1] - pad, hi[1] + pad]
    times = read_times(args.folder, args.prefix)
    for i in chosen:
        fig, ax = plt.subplots(figsize=(10, 4.2))
        b = meshio.read(blocks[i])
        p = read(particles[i]) if i < len(particles) else None
        sm = draw(ax, b, p, vmax, limits)
        fig.colorbar(sm, ax=ax, label="displacement (m)", shrink=0.8)
        title = f"{args.prefix}, frame {i}"
        if i < len(times):
            title += f", t = {times[i]:.3g} s"
        ax.set_title(title)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        fig.tight_layout()
        fig.savefig(os.path.join(out, f"{args.prefix}_{i:05d}.png"), dpi=110)
        plt.close(fig)
    plot_points(args.folder, args.prefix, out)
    plot_globals(args.folder, args.prefix, out)
    print(f"plot_frames: {len(chosen)} frames and the monitor plots in {out}")


def read_times(folder, prefix):
    """Frame times from the .pvd (part 0 entries)."""
    path = os.path.join(folder, f"{prefix}.pvd")
    if not os.path.exists(path):
        return []
    times = []
    with open(path) as f:
        for line in f:
            if 'part="0"' in line and "timestep=" in line:
                times.append(float(line.split('timestep="')[1].split('"')[0]))
    return times


if __name__ == "__main__":
    main()
