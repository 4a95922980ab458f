#!/usr/bin/env python3
"""sweep_effects.py - speed against error of brixel_effects.hlsli: `brixel render` over its settings, on
several scenes, with a CSV and a plot (`make effects-sweep`, docs/effects.md).

usage: python3 tools/lab/render/sweep_effects.py BRIXEL OUT_DIR [--quick]
       python3 tools/lab/render/sweep_effects.py --plot CSV PNG     (the plot again from a sweep's CSV)

For each scene (the bunny, the teapot, proc:room; 3 cascades, 256 x 256) it runs `brixel render` with the
default settings and then varies one setting at a time:
  samples          AO rays per pixel 4 .. 128 with shadow rays per pixel half as many (2 .. 64)
  max_iterations   steps per effect ray 32 .. 512
  bias             start offset of effect rays 0.5 .. 3 brixels
Every run's JSON is kept in OUT_DIR/json/; OUT_DIR/effects_sweep.csv has one row per run and effect
(scene, setting, value, effect, mean/p95/max abs error, ms, embree_ms); OUT_DIR/effects_sweep.png plots
mean abs error (left) and p95 (right) against the field's ms per frame, one line per scene and effect
along the samples series, the default setting circled, with the other series as small markers.
--quick: 128 x 128 and the samples series only.
Exit status: 0 on success, 1 when a run fails, 2 on bad arguments.
"""
import csv
import json
import os
import subprocess
import sys

SCENES = [("bunny", "data/meshes/bunny.obj"), ("teapot", "data/meshes/teapot.obj"), ("room", "proc:room")]
DEFAULT = {"samples": (32, 16), "max_iterations": 128, "bias": 1.0}  # bx_effect_defaults
SERIES = {
    "samples": [(4, 2), (8, 4), (16, 8), (32, 16), (64, 32), (128, 64)],
    "max_iterations": [32, 64, 128, 256, 512],
    "bias": [0.5, 1.0, 1.5, 2.0, 3.0],
}


def arguments(setting, value):
    if setting == "samples":
        return ["--samples", "%d,%d" % value]
    if setting == "max_iterations":
        return ["--max-iterations", str(value)]
    return ["--bias", str(value)]


def label(value):
    return "%d,%d" % value if isinstance(value, tuple) else str(value)


def read_csv(path):
    rows = []
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            for key in ("mean_abs_error", "p95_abs_error", "max_abs_error", "ms", "embree_ms"):
                r[key] = float(r[key])
            r["default"] = int(r["default"])
            rows.append(r)
    return rows


def main(argv):
    if len(argv) == 4 and argv[1] == "--plot":
        plot(read_csv(argv[2]), argv[3])
        print("wrote " + argv[3])
        return 0
    if len(argv) < 3 or (len(argv) == 4 and argv[3] != "--quick") or len(argv) > 4:
        print(__doc__)
        return 2
    brixel, out = argv[1], argv[2]
    quick = len(argv) == 4
    size = "128" if quick else "256"
    series = {"samples": SERIES["samples"]} if quick else SERIES
    os.makedirs(os.path.join(out, "json"), exist_ok=True)
    rows = []
    for scene, mesh in SCENES:
        for setting, values in series.items():
            for value in values:
                name = "%s_%s_%s" % (scene, setting, label(value).replace(",", "-"))
                path = os.path.join(out, "json", name + ".json")
                command = [brixel, "render", mesh, "--cascades", "3", "--width", size, "--height", size,
                           "--image", os.path.join(out, "json", name + ".png"), "--json", path]
                command += arguments(setting, value)
                run = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
                if run.returncode != 0:
                    print(run.stdout + "sweep_effects: failed: " + " ".join(command), file=sys.stderr)
                    return 1
                with open(path) as f:
                    result = json.load(f)
                for effect in ("ao", "shadow"):
                    e = result[effect]
                    rows.append({"scene": scene, "setting": setting, "value": label(value), "effect": effect,
                                 "mean_abs_error": e["mean_abs_error"], "p95_abs_error": e["p95_abs_error"],
                                 "max_abs_error": e["max_abs_error"], "ms": e["ms"], "embree_ms": e["embree_ms"],
                                 "default": int(value == DEFAULT[setting])})
                print("%-8s %-15s %-7s ao %.4f/%.4f %.1f ms  shadow %.4f/%.4f %.1f ms" % (
                    scene, setting, label(value), result["ao"]["mean_abs_error"], result["ao"]["p95_abs_error"],
                    result["ao"]["ms"], result["shadow"]["mean_abs_error"], result["shadow"]["p95_abs_error"],
                    result["shadow"]["ms"]))
    with open(os.path.join(out, "effects_sweep.csv"), "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        writer.writeheader()
        writer.writerows(rows)
    plot(rows, os.path.join(out, "effects_sweep.png"))
    print("wrote %s and %s" % (os.path.join(out, "effects_sweep.csv"), os.path.join(out, "effects_sweep.png")))
    return 0


def plot(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(13, 5.5))
    colours = {"bunny": "tab:blue", "teapot": "tab:orange", "room": "tab:green"}
    markers = {"ao": "o", "shadow": "s"}
    styles = {"ao": "-", "shadow": "--"}
    for ax, key, title in ((axes[0], "mean_abs_error", "mean abs error"), (axes[1], "p95_abs_error", "p95 abs error")):
        for scene in colours:
            for effect in markers:
                line = [r for r in rows if r["scene"] == scene and r["effect"] == effect and r["setting"] == "samples"]
                if line:
                    ax.plot([r["ms"] for r in line], [r[key] for r in line], styles[effect], marker=markers[effect],
                            color=colours[scene], label="%s %s (samples)" % (scene, effect))
                    for r in line:
                        ax.annotate(r["value"] if effect == "ao" else r["value"].split(",")[1], (r["ms"], r[key]),
                                    fontsize=6, textcoords="offset points", xytext=(3, 3))
                others = [r for r in rows if r["scene"] == scene and r["effect"] == effect and r["setting"] != "samples"]
                ax.scatter([r["ms"] for r in others], [r[key] for r in others], s=10, marker="x", color=colours[scene])
                default = [r for r in line if r["default"]]
                ax.scatter([r["ms"] for r in default], [r[key] for r in default], s=160, facecolors="none",
                           edgecolors="black")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("field ms per frame (GPU timestamps of the effect's pass; lavapipe here)")
        ax.set_ylabel(title + " against Embree (256 rays per pixel)")
        ax.set_title(title)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle("brixel render, 256 x 256, 3 cascades: lines vary the rays per pixel (labels: AO,shadow or shadow), "
                 "x: max_iterations and bias, circle: the defaults", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


if __name__ == "__main__":
    sys.exit(main(sys.argv))
