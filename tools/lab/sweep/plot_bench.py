#!/usr/bin/env python3
"""plot_bench.py - the plots of `brixel bench --sweep` (tools/lab/sweep/sweep.h) from its CSV (tools/lab/bench/bench.cpp csv_header).

usage: python3 tools/lab/sweep/plot_bench.py SWEEP.csv OUT_DIR

Writes into OUT_DIR (matplotlib, Agg backend, no display needed):
  bake_vs_error.png       x: bake ms (log), y: distance near p99 (left) and local p99 / OpenVDB band p99
                          (right) (brixels, log). Brixel: one point per row,
                          labelled by its setting (the bunny) or its mesh; OpenVDB (meshToLevelSet at voxel =
                          brixel): one marker per distinct (mesh, voxel size), x = openvdb_ms, y = openvdb_error_p99.
                          Rows without distance figures (--no-accuracy, empty cells) are left out.
  trace_vs_error.png      x: trace Mrays/s (log); left y: ray error 1 - agreement, right y: dt p99 (brixels),
                          both log. Embree (exact by definition: error 0) is drawn at the floor named in the title,
                          one point per distinct (mesh, voxel size) as its rays differ; Brixel values of 0 too.
  scaling_triangles.png   x: triangles (log); left: bake ms of Brixel and OpenVDB, right: trace Mrays/s of Brixel
                          and Embree, for the proc:blob-N series (rows with setting "default"), the bunny marked.
  scaling_voxel_size.png  x: voxel size / fitted default, on the bunny ("default" and "voxel=*" rows): bake ms
                          (Brixel, OpenVDB), bricks, memory MiB (Brixel field, OpenVDB grid), trace Mrays/s
                          (Brixel, Embree).
A plot whose rows are missing (e.g. the quick sweep has no voxel rows) is still written, with what there is.
Exit status: 0 on success, 1 on a bad CSV, 2 on bad arguments or without matplotlib.
"""
import csv
import math
import os
import sys

FLOOR_RAY_ERROR = 1e-4   # 1 - agreement of 0 (Embree by definition) is drawn here on the log axis
FLOOR_DT = 1e-3          # dt p99 of 0 (Embree) is drawn here, brixels
FLOOR_NEAR = 1e-5        # OpenVDB's near error can be ~0 on smooth closed meshes, brixels

REQUIRED = ["mesh", "setting", "triangles", "voxel_scale", "bake_ms", "trace_mrays", "bricks", "field_bytes",
            "near_p99", "agreement", "dt_p99", "openvdb_ms", "openvdb_bytes", "openvdb_error_p99", "embree_mrays"]


def num(row, key):
    """The cell as a float, or None when empty / not a number."""
    v = row.get(key, "")
    if v is None or v.strip() == "":
        return None
    try:
        f = float(v)
    except ValueError:
        return None
    return f if math.isfinite(f) else None


def read_rows(path):
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        missing = [k for k in REQUIRED if k not in (reader.fieldnames or [])]
        if missing:
            raise ValueError("%s: missing columns %s" % (path, ", ".join(missing)))
        return list(reader)


def short(mesh):
    return mesh[5:] if mesh.startswith("proc:") else mesh


def label(row):
    return row["setting"] if row["mesh"] == "bunny" else short(row["mesh"]) + (
        "" if row["setting"] == "default" else " " + row["setting"])


def peer_key(row):
    return (row["mesh"], num(row, "voxel_scale"))


def peer_name(key):
    mesh, scale = key
    return "%s %gx" % (short(mesh), scale if scale is not None else float("nan"))


def distinct_peers(rows, *cols):
    """One row per distinct (mesh, voxel scale) holding every column in cols, first seen first."""
    seen, out = set(), []
    for r in rows:
        k = peer_key(r)
        if k in seen or any(num(r, c) is None for c in cols):
            continue
        seen.add(k)
        out.append(r)
    return out


def annotate_all(ax, pts):
    """Label points (x, y, text) on log axes: points within ~2% on both axes share one label; a label near
    an earlier one (within ~60% in x and ~12% in y) is moved up to the lowest free line."""
    groups = []
    for x, y, text in pts:
        for g in groups:
            if abs(math.log10(x / g[0])) < 0.01 and abs(math.log10(y / g[1])) < 0.01:
                g[2].append(text)
                break
        else:
            groups.append((x, y, [text]))
    placed = []
    for x, y, texts in groups:
        used = {pl for px, py, pl in placed if abs(math.log10(x / px)) < 0.2 and abs(math.log10(y / py)) < 0.05}
        line = min(k for k in range(len(used) + 1) if k not in used)
        placed.append((x, y, line))
        ax.annotate(", ".join(texts), (x, y), textcoords="offset points", xytext=(4, 4 + 9 * line), fontsize=7)


MARKERS = ["s", "D", "^", "v", "P", "X", "*", "h", "<", ">", "p", "8"]


def no_data(ax, what):
    ax.text(0.5, 0.5, "no %s in this sweep" % what, ha="center", va="center", transform=ax.transAxes, color="0.4")


def finish_panel(ax, has_data, missing, xlabel, ylabel, legend_size=7, xlog=True, title=None):
    """Axes of one panel: its legend, or a note naming the `missing` data; log scales (x only if xlog)."""
    if has_data:
        ax.legend(fontsize=legend_size, loc="best")
    else:
        no_data(ax, missing)
    if xlog:
        ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title, fontsize=9)
    ax.grid(True, which="both", alpha=0.3)


def save_figure(plt, fig, title, out, name):
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    path = os.path.join(out, name + ".png")
    fig.savefig(path, dpi=120)
    plt.close(fig)
    print("wrote " + path)


def bake_error_panel(ax, rows, brixel_col, vdb_col, ylabel, title):
    pts = [r for r in rows if num(r, "bake_ms") and num(r, brixel_col) is not None]
    xy = [(num(r, "bake_ms"), max(num(r, brixel_col), FLOOR_NEAR), label(r)) for r in pts]
    if xy:
        ax.scatter([p[0] for p in xy], [p[1] for p in xy], color="C0", marker="o", zorder=3)
    annotate_all(ax, xy)
    if pts:
        ax.scatter([], [], color="C0", marker="o", label="Brixel (one point per row)")
    vdb = distinct_peers(rows, "openvdb_ms", vdb_col)
    for i, r in enumerate(vdb):
        ax.scatter([num(r, "openvdb_ms")], [max(num(r, vdb_col), FLOOR_NEAR)], color="C3",
                   marker=MARKERS[i % len(MARKERS)], s=50, zorder=3, label="OpenVDB " + peer_name(peer_key(r)))
    finish_panel(ax, pts or vdb, "bake time with a distance error", "bake time (ms, log)",
                 ylabel + " (brixels, log; < %g drawn at %g)" % (FLOOR_NEAR, FLOOR_NEAR), legend_size=6, title=title)


def plot_bake_vs_error(plt, rows, out):
    fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(15, 6))
    bake_error_panel(ax0, rows, "near_p99", "openvdb_error_p99", "distance near p99",
                     "near: samples within 1 brixel of the surface (Brixel: R8 quantisation floor 0.027)")
    bake_error_panel(ax1, rows, "local_p99", "openvdb_error_band_p99", "local p99 (Brixel) / band p99 (OpenVDB)",
                     "every stored sample: Brixel's non-saturated brixels, OpenVDB's narrow band")
    skipped = [label(r) for r in rows if num(r, "near_p99") is None]
    save_figure(plt, fig, "Bake time vs distance error (OpenVDB: meshToLevelSet at voxel = brixel)" +
                ("\nno distance figures (not measured): " + ", ".join(skipped) if skipped else ""), out,
                "bake_vs_error")


def plot_trace_vs_error(plt, rows, out):
    fig, axes = plt.subplots(1, 2, figsize=(13, 5.5))
    panels = [(axes[0], lambda r: None if num(r, "agreement") is None else 1.0 - num(r, "agreement"),
               FLOOR_RAY_ERROR, "ray error 1 - agreement (log; 0 drawn at %g)" % FLOOR_RAY_ERROR),
              (axes[1], lambda r: num(r, "dt_p99"), FLOOR_DT, "dt p99 (brixels, log; 0 drawn at %g)" % FLOOR_DT)]
    emb = distinct_peers(rows, "embree_mrays")
    for ax, err, floor, ylabel in panels:
        pts = [r for r in rows if num(r, "trace_mrays") and err(r) is not None]
        xy = [(num(r, "trace_mrays"), max(err(r), floor), label(r)) for r in pts]
        if xy:
            ax.scatter([p[0] for p in xy], [p[1] for p in xy], color="C0", marker="o", zorder=3)
        annotate_all(ax, xy)
        if pts:
            ax.scatter([], [], color="C0", marker="o", label="Brixel (one point per row)")
        for i, r in enumerate(emb):
            ax.scatter([num(r, "embree_mrays")], [floor], color="C2", marker=MARKERS[i % len(MARKERS)], s=50,
                       zorder=3, label="Embree " + peer_name(peer_key(r)) + " (exact: 0)")
        finish_panel(ax, pts or emb, "trace figures", "trace throughput (Mrays/s, log)", ylabel)
    save_figure(plt, fig, "Trace throughput vs ray error; log axes, Embree (error 0 by definition) drawn at the "
                "floor (%g / %g brixel)" % (FLOOR_RAY_ERROR, FLOOR_DT), out, "trace_vs_error")


def series(ax, rows, xcol, ycol, scale=1.0, **kw):
    pts = sorted((num(r, xcol), num(r, ycol) * scale) for r in rows
                 if num(r, xcol) is not None and num(r, ycol) is not None)
    if pts:
        ax.plot([p[0] for p in pts], [p[1] for p in pts], **kw)
    return len(pts)


def plot_scaling_triangles(plt, rows, out):
    blobs = [r for r in rows if r["mesh"].startswith("proc:blob-") and r["setting"] == "default"]
    bunny = [r for r in rows if r["mesh"] == "bunny" and r["setting"] == "default"]
    fig, axes = plt.subplots(1, 2, figsize=(13, 5.5))
    for ax, mine, peer, peer_name_, ylabel in [
            (axes[0], "bake_ms", "openvdb_ms", "OpenVDB meshToLevelSet", "bake time (ms, log)"),
            (axes[1], "trace_mrays", "embree_mrays", "Embree rtcIntersect1", "trace throughput (Mrays/s, log)")]:
        n = series(ax, blobs, "triangles", mine, marker="o", color="C0", label="Brixel, proc:blob-N")
        n += series(ax, blobs, "triangles", peer, marker="s", color="C3" if peer == "openvdb_ms" else "C2",
                    linestyle="--", label=peer_name_ + ", proc:blob-N")
        for r in blobs:
            if num(r, mine) is not None:
                ax.annotate(short(r["mesh"]), (num(r, "triangles"), num(r, mine)), textcoords="offset points",
                            xytext=(4, 4), fontsize=7)
        for r in bunny:
            if num(r, mine) is not None:
                ax.scatter([num(r, "triangles")], [num(r, mine)], marker="*", s=120, color="C0", zorder=3,
                           label="Brixel, bunny")
                n += 1
            if num(r, peer) is not None:
                ax.scatter([num(r, "triangles")], [num(r, peer)], marker="*", s=120, zorder=3,
                           color="C3" if peer == "openvdb_ms" else "C2", label=peer_name_ + ", bunny")
                n += 1
        finish_panel(ax, n > 0, "blob or bunny rows", "triangles (log)", ylabel)
    save_figure(plt, fig, "Scaling with triangle count (proc:blob-N: one surface, one grid, voxel 0.04; bunny "
                "marked)", out, "scaling_triangles")


def plot_scaling_voxel(plt, rows, out):
    vox = [r for r in rows if r["mesh"] == "bunny" and (r["setting"] == "default" or r["setting"].startswith("voxel="))]
    fig, axes = plt.subplots(1, 4, figsize=(18, 5))
    mib = 1.0 / 1048576.0
    panels = [
        (axes[0], [("bake_ms", 1.0, "Brixel", "C0", "o"), ("openvdb_ms", 1.0, "OpenVDB", "C3", "s")], "bake time (ms)"),
        (axes[1], [("bricks", 1.0, "Brixel bricks", "C0", "o")], "bricks"),
        (axes[2], [("field_bytes", mib, "Brixel field", "C0", "o"), ("openvdb_bytes", mib, "OpenVDB grid", "C3", "s")],
         "memory (MiB)"),
        (axes[3], [("trace_mrays", 1.0, "Brixel", "C0", "o"), ("embree_mrays", 1.0, "Embree", "C2", "s")],
         "trace throughput (Mrays/s)"),
    ]
    for ax, lines, ylabel in panels:
        n = 0
        for col, scale, name, color, marker in lines:
            n += series(ax, vox, "voxel_scale", col, scale, marker=marker, color=color, label=name,
                        linestyle="-" if color == "C0" else "--")
        finish_panel(ax, n > 0, "bunny voxel rows", "voxel size / fitted default (bunny)", ylabel + ", log",
                     xlog=False)
    save_figure(plt, fig, "Scaling with voxel size on the bunny (OpenVDB at voxel = brixel of each row; Embree on "
                "each row's rays)", out, "scaling_voxel_size")


def main(argv):
    if len(argv) != 3:
        sys.stderr.write(__doc__.split("\n\n")[1] + "\n")
        return 2
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:
        sys.stderr.write("plot_bench.py: needs matplotlib (Debian: python3-matplotlib): %s\n" % e)
        return 2
    csv_path, out = argv[1], argv[2]
    try:
        rows = read_rows(csv_path)
    except (OSError, ValueError, csv.Error) as e:
        sys.stderr.write("plot_bench.py: %s\n" % e)
        return 1
    os.makedirs(out, exist_ok=True)
    plot_bake_vs_error(plt, rows, out)
    plot_trace_vs_error(plt, rows, out)
    plot_scaling_triangles(plt, rows, out)
    plot_scaling_voxel(plt, rows, out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
