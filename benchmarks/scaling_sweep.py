"""Cost of a grasp on `native` against objects per bin and against batch size, with a plot.

    python benchmarks/scaling_sweep.py [--grasps 32] [--objects 10,20,30,40,50] [--batches 2,8,32,64]

Objects sweep at --batch-for-objects; batch sweep at 40 objects. Writes
benchmarks/results/scaling_sweep.json and scaling_sweep.png.
"""

import argparse
import json
import os
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from _common import RESULTS, add_scene_args, save  # noqa: E402
from mogx.models.scene import SceneConfig  # noqa: E402
from mogx.rollout.config import GraspConfig  # noqa: E402
from mogx.rollout.engine import GraspEngine  # noqa: E402


def measure(kind: str, size: str, n_objects: int, batch: int, grasps: int) -> dict:
    engine = GraspEngine(SceneConfig(kind, size, n_objects), GraspConfig(), seed=0, backend="native",
                         batch_size=batch)
    engine.run(np.arange(1))  # the jitted policy compiles once per batch shape: not part of the cost
    start = time.perf_counter()
    rows = engine.run(np.arange(grasps))
    seconds = time.perf_counter() - start
    steps = int(rows["n_ticks"].sum()) * engine.config.substeps
    return dict(n_objects=n_objects, batch=batch, grasps=grasps, grasps_per_s=grasps / seconds,
                ms_per_grasp=1000 * seconds / grasps, us_per_step=1e6 * seconds / steps * os.cpu_count(),
                success_rate=float(rows["success"].mean()))


def plot(result: dict, batch_for_objects: int, path: Path) -> None:
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    a.plot([r["n_objects"] for r in result["objects"]], [r["ms_per_grasp"] for r in result["objects"]], "o-")
    a.set(xlabel="objects per bin", ylabel="wall ms per grasp", title=f"batch {batch_for_objects}")
    batches = [r["batch"] for r in result["batches"]]
    b.semilogx(batches, [r["ms_per_grasp"] for r in result["batches"]], "o-")
    b.set(xlabel="batch size", ylabel="wall ms per grasp", title="40 objects")
    b.set_xticks(batches, [str(x) for x in batches])
    b.minorticks_off()
    for ax in (a, b):
        ax.set_ylim(bottom=0)
        ax.grid(alpha=0.3)
    fig.suptitle(f"native, {result['kind']} {result['size']}, {result['machine']}")
    fig.tight_layout()
    fig.savefig(path, dpi=100)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_scene_args(parser)
    parser.add_argument("--grasps", type=int, default=32)
    parser.add_argument("--objects", default="10,20,30,40,50")
    parser.add_argument("--batches", default="2,8,32,64")
    parser.add_argument("--batch-for-objects", type=int, default=32)
    parser.add_argument("--replot", action="store_true", help="redraw the plot from the saved JSON")
    args = parser.parse_args()
    if args.replot:
        saved = json.loads((RESULTS / "scaling_sweep.json").read_text())
        return plot(saved, args.batch_for_objects, RESULTS / "scaling_sweep.png")
    result = {"machine": f"{os.cpu_count()} CPU threads", "kind": args.kind, "size": args.size,
              "objects": [], "batches": []}
    for n in map(int, args.objects.split(",")):
        row = measure(args.kind, args.size, n, args.batch_for_objects, args.grasps)
        result["objects"].append(row)
        print(f"objects {n:3d} batch {args.batch_for_objects:3d}: {row['grasps_per_s']:.2f} grasps/s, "
              f"{row['us_per_step']:.0f} us per physics step per thread", flush=True)
    for b in map(int, args.batches.split(",")):
        row = measure(args.kind, args.size, 40, b, max(args.grasps, b))
        result["batches"].append(row)
        print(f"objects  40 batch {b:3d}: {row['grasps_per_s']:.2f} grasps/s, "
              f"{row['us_per_step']:.0f} us per physics step per thread", flush=True)
    out = save("scaling_sweep", result, show=False).parent
    plot(result, args.batch_for_objects, out / "scaling_sweep.png")


if __name__ == "__main__":
    main()
