"""Cost of a grasp on `native` against objects per bin and against batch size, with a plot.

    python benchmarks/scaling_sweep.py [--grasps 32] [--objects 10,20,30,40,50,60,70,80] [--batches 2,8,32,64]
        [--compare "NAME=VALUE ..."] [--name scaling_sweep]

The objects sweep runs at --batch-for-objects, the batch sweep at --n-objects (the
default fill). --compare also measures every point with those settings (`python -m mogx.collect
--set`'s names) on top of the defaults, right after the defaults' measurement of the
same point, so that the machine's drift hits both alike; the plot draws both. Writes
benchmarks/results/NAME.json and NAME.png.
"""

import argparse
import json
import os
import textwrap
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from _common import RESULTS, add_scene_args, command_line, positive_int, positive_ints, result_name, save  # noqa: E402
from mogx.rollout.engine import GraspEngine  # noqa: E402
from mogx.rollout.settings import kind_configs, parse_settings  # noqa: E402


def measure(kind: str, size: str, settings: dict, n_objects: int, batch: int, grasps: int) -> dict:
    grasp, scene = kind_configs(kind, size, n_objects=n_objects, settings=settings)
    engine = GraspEngine(scene, grasp, seed=0, backend="native", batch_size=batch)
    engine.run(np.arange(1))  # the jitted policy compiles once per batch shape: not part of the cost
    start = time.perf_counter()
    rows = engine.run(np.arange(grasps))
    seconds = time.perf_counter() - start
    steps = int(rows["n_ticks"].sum()) * engine.config.substeps
    return dict(n_objects=n_objects, batch=batch, grasps=grasps, grasps_per_s=grasps / seconds,
                ms_per_grasp=1000 * seconds / grasps, us_per_step=1e6 * seconds / steps * os.cpu_count(),
                steps_per_grasp=steps / grasps, success_rate=float(rows["success"].mean()))


def plot(result: dict, path: Path) -> None:
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4.6))
    captions = []
    for setting, curves in result["settings"].items():
        label = setting if setting == "defaults" else "compared"  # a settings string is too long for a legend
        if label != setting:
            captions.append(textwrap.fill(f"compared: {setting}", 130))
        a.plot([r["n_objects"] for r in curves["objects"]], [r["ms_per_grasp"] for r in curves["objects"]], "o-",
               label=label)
        batches = [r["batch"] for r in curves["batches"]]
        b.semilogx(batches, [r["ms_per_grasp"] for r in curves["batches"]], "o-", label=label)
        b.set_xticks(batches, [str(x) for x in batches])
    a.set(xlabel="objects per bin", ylabel="wall ms per grasp", title=f"batch {result['batch_for_objects']}")
    b.set(xlabel="batch size", ylabel="wall ms per grasp", title=f"{result['batch_objects']} objects")
    b.minorticks_off()
    for ax in (a, b):
        ax.set_ylim(bottom=0)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"native, {result['kind']} {result['size']}, {result['machine']}")
    fig.text(0.01, 0.01, "\n".join(captions), fontsize=8, va="bottom")
    fig.tight_layout(rect=(0, 0.04 * len(captions), 1, 1))
    fig.savefig(path, dpi=100)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_scene_args(parser)
    parser.add_argument("--grasps", type=positive_int, default=32)
    parser.add_argument("--objects", type=positive_ints, default=[10, 20, 30, 40, 50, 60, 70, 80])
    parser.add_argument("--batches", type=positive_ints, default=[2, 8, 32, 64])
    parser.add_argument("--batch-for-objects", type=positive_int, default=32)
    parser.add_argument("--compare", default="", metavar="'NAME=VALUE ...'", help="settings measured beside the defaults")
    parser.add_argument("--name", type=result_name, default="scaling_sweep", help="results: benchmarks/results/NAME.json")
    parser.add_argument("--replot", action="store_true", help="redraw the plot from the saved JSON")
    args = parser.parse_args()
    if args.replot:
        saved = json.loads((RESULTS / f"{args.name}.json").read_text())
        if "settings" not in saved:  # written before --compare: one setting, batch sweep at 40 objects
            saved.update(settings={"defaults": {"objects": saved["objects"], "batches": saved["batches"]}},
                         batch_for_objects=args.batch_for_objects, batch_objects=40)
        return plot(saved, RESULTS / f"{args.name}.png")
    labels = {"defaults": {}}
    try:
        if args.compare:
            labels[args.compare] = parse_settings(args.compare.split())
        for settings in labels.values():
            kind_configs(args.kind, args.size, settings)
    except ValueError as error:
        parser.error(str(error))
    batch_objects = args.n_objects
    result = {"command": command_line("benchmarks/scaling_sweep.py"),
              "machine": f"{os.cpu_count()} CPU threads", "kind": args.kind, "size": args.size,
              "batch_for_objects": args.batch_for_objects, "batch_objects": batch_objects,
              "settings": {label: {"settings": settings, "objects": [], "batches": []}
                           for label, settings in labels.items()}}
    points = [("objects", n, args.batch_for_objects, args.grasps) for n in args.objects]
    points += [("batches", batch_objects, b, max(args.grasps, b)) for b in args.batches]
    for sweep, n_objects, batch, grasps in points:
        for label, settings in labels.items():
            row = measure(args.kind, args.size, settings, n_objects, batch, grasps)
            result["settings"][label][sweep].append(row)
            print(f"{label:20.20s} objects {n_objects:3d} batch {batch:3d}: {row['grasps_per_s']:.2f} grasps/s, "
                  f"{row['us_per_step']:.0f} us per physics step per thread, {row['steps_per_grasp']:.0f} steps a grasp",
                  flush=True)
    out = save(args.name, result, show=False)
    plot(result, out.with_suffix(".png"))


if __name__ == "__main__":
    main()
