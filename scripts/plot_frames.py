#!/usr/bin/python3
"""Renders the VTK frames of a landslide run to PNG and plots its monitors.

    plot_frames.py DIR --prefix NAME [--max-frames N] [--range XMIN XMAX YMIN YMAX]

Reads DIR/NAME_blocks_*.vtu and DIR/NAME_particles_*.vtu (written by bpcm::model_frames) with
meshio and draws each frame as blocks (filled triangles, each body outlined; in 3D the triangle faces
seen from +z) and particles (discs), coloured by displacement magnitude on one scale for the
whole run: soil in viridis, blocks in a warm map of their own, fixed bodies in grey,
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
from matplotlib.collections import EllipseCollection, LineCollection, PolyCollection  # noqa: E402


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
    with the mean displacement magnitude of their nodes and the body of each."""
    alive = np.concatenate([np.asarray(a).ravel() for a in mesh.cell_data.get("alive", [])])
    body = np.concatenate([np.asarray(a).ravel() for a in mesh.cell_data.get("body", [])])
    disp = np.linalg.norm(np.asarray(mesh.point_data["displacement"]), axis=1)
    xy = np.asarray(mesh.points)[:, :2]
    tri = cells_of(mesh, "triangle")
    cells = len(cells_of(mesh, "triangle")) or len(cells_of(mesh, "tetra"))
    if len(body) != cells:  # frames without the body field: one body
        body = np.zeros(cells, dtype=int)
    if len(tri) == 0:
        tets = cells_of(mesh, "tetra")
        live = alive[: len(tets)] > 0.5 if len(alive) else np.ones(len(tets), bool)
        keep, kb = tets[live], body[: len(tets)][live]
        tri = np.concatenate([keep[:, [0, 1, 2]], keep[:, [0, 1, 3]], keep[:, [0, 2, 3]],
                              keep[:, [1, 2, 3]]]) if len(keep) else np.zeros((0, 3), int)
        tb = np.tile(kb, 4)
    else:
        live = alive > 0.5 if len(alive) else np.ones(len(tri), bool)
        tri, tb = tri[live], body[live]
    return xy[tri], disp[tri].mean(axis=1) if len(tri) else np.zeros(0), tb, tri, xy


def fixed_bodies(mesh):
    """Bodies none of whose nodes has moved: the bed and other fixed blocks, drawn in grey."""
    disp = np.linalg.norm(np.asarray(mesh.point_data["displacement"]), axis=1)
    body = np.concatenate([np.asarray(a).ravel() for a in mesh.cell_data.get("body", [])])
    cells = [b.data for b in mesh.cells if b.type in ("triangle", "tetra")]
    if not cells or len(body) != sum(len(c) for c in cells):
        return set()
    moved = {}
    for c, b in zip(np.concatenate(cells), body):
        moved[int(b)] = moved.get(int(b), False) or bool(disp[c].max() > 0.0)
    return {b for b, m in moved.items() if not m}


def outline(tri, tb, xy):
    """Segments of the boundary of each body (edges that only one of its triangles has), so a
    block stands out from the soil around it and from the blocks it touches."""
    count = {}
    for t, b in zip(tri, tb):
        for i, j in ((0, 1), (1, 2), (2, 0)):
            key = (int(b), min(t[i], t[j]), max(t[i], t[j]))
            count[key] = count.get(key, 0) + 1
    return [xy[[i, j]] for (_, i, j), n in count.items() if n == 1]


# Soil (particles) in viridis, rock blocks in a warm map that starts at a light orange, so even
# a block at rest stands out from soil at rest; fixed bodies (the bed) in grey.
SOIL_MAP, BLOCK_MAP, FIXED_GREY = "viridis", "YlOrBr", "0.72"


def draw(ax, blocks, particles, vmax, limits, fixed):
    norm = matplotlib.colors.Normalize(0.0, vmax)
    soil, rock = plt.get_cmap(SOIL_MAP), plt.get_cmap(BLOCK_MAP)
    polys, colours, tb, tri, xy = block_polygons(blocks)
    if len(polys):
        faces = rock(0.2 + 0.8 * norm(colours))
        is_fixed = np.array([int(b) in fixed for b in tb], dtype=bool)
        faces[is_fixed] = matplotlib.colors.to_rgba(FIXED_GREY)
        ax.add_collection(PolyCollection(polys, facecolors=faces, edgecolors="0.35",
                                         linewidths=0.1))
        if blocks.cells and cells_of(blocks, "triangle").size:
            ax.add_collection(LineCollection(outline(tri, tb, xy), colors="k", linewidths=0.7))
    if particles is not None and len(particles.points):
        xy = np.asarray(particles.points)[:, :2]
        r = np.asarray(particles.point_data["radius"]).ravel()
        d = np.linalg.norm(np.asarray(particles.point_data["displacement"]), axis=1)
        ax.add_collection(EllipseCollection(2 * r, 2 * r, np.zeros_like(r), units="xy",
                                            offsets=xy, offset_transform=ax.transData,
                                            facecolors=soil(norm(d)), edgecolors="none"))
    ax.set_xlim(limits[0], limits[1])
    ax.set_ylim(limits[2], limits[3])
    ax.set_aspect("equal")
    rock_scale = matplotlib.colors.LinearSegmentedColormap.from_list(
        "rock", rock(np.linspace(0.2, 1.0, 256)))
    return (matplotlib.cm.ScalarMappable(norm=norm, cmap=soil),
            matplotlib.cm.ScalarMappable(norm=norm, cmap=rock_scale))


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
    # The colour scale: the largest displacement in the picture at the last frame (a particle
    # that fell off the end of a run-out would otherwise stretch it to kilometres).
    vmax = 1e-9
    for mesh in (last_b, last_p):
        if mesh is None or not len(mesh.points):
            continue
        xy = np.asarray(mesh.points)[:, :2]
        inside = ((xy[:, 0] >= limits[0]) & (xy[:, 0] <= limits[1]) & (xy[:, 1] >= limits[2])
                  & (xy[:, 1] <= limits[3]))
        d = np.linalg.norm(np.asarray(mesh.point_data["displacement"]), axis=1)[inside]
        if len(d):
            vmax = max(vmax, d.max())
    times = read_times(args.folder, args.prefix)
    fixed = fixed_bodies(last_b)
    for i in chosen:
        fig, (ax, cax_rock, cax_soil) = plt.subplots(
            1, 3, figsize=(11, 4.2), gridspec_kw={"width_ratios": [60, 1, 1]})
        b = meshio.read(blocks[i])
        p = read(particles[i]) if i < len(particles) else None
        soil, rock = draw(ax, b, p, vmax, limits, fixed)
        fig.colorbar(rock, cax=cax_rock, label="blocks: displacement (m)")
        fig.colorbar(soil, cax=cax_soil, label="soil: displacement (m)")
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
