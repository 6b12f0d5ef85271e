"""MJX on an accelerator: grasps/s for 1k to 16k scenes at once, beside `native` on the same machine's CPU.

    python benchmarks/gpu_mjx.py                     # on a GPU machine: the whole table
    python benchmarks/gpu_mjx.py --batches 4 --n-objects 5 --native-grasps 4 --allow-cpu   # a smoke test

For each MJX backend (--backends: mjx-warp, MuJoCo Warp, first; then mjx, MJX-JAX) and
batch size: compile time (first call, persistent cache in $MOGX_CACHE/jax) and the median of --repeats timed calls of that many grasps. Then `native` on
all CPU threads of this machine on --native-grasps grasps. The goal for a GPU
machine is 20 x the 2-core machine's native figure (benchmarks/README.md).
Writes benchmarks/results/gpu_mjx.json.
"""

import argparse
import itertools
import json
import os
import statistics
import time

import jax
import numpy as np

from _common import RESULTS, add_scene_args, mjx_backends, positive_int, positive_ints, save
from mogx.models.scene import SceneConfig
from mogx.rollout.config import GraspConfig
from mogx.rollout.engine import MJX_BACKENDS, GraspEngine



def two_core_native_grasps_per_s() -> float:
    """The 2-core machine's native figure, as rollout_throughput.py last measured it there (committed JSON)."""
    return json.loads((RESULTS / "rollout_throughput.json").read_text())["native_grasps_per_s"]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_scene_args(parser)
    parser.add_argument("--batches", type=positive_ints, default="1024,2048,4096,8192,16384")
    parser.add_argument("--repeats", type=positive_int, default=2)
    parser.add_argument("--native-grasps", type=positive_int, default=128)
    parser.add_argument("--backends", type=mjx_backends, default="mjx-warp,mjx",
                        help=f"comma-separated, of: {', '.join(MJX_BACKENDS)}")
    parser.add_argument("--allow-cpu", action="store_true", help="run even where JAX sees no accelerator")
    args = parser.parse_args()
    device = jax.devices()[0]
    if device.platform == "cpu" and not args.allow_cpu:
        parser.error("JAX sees no GPU or TPU (devices: cpu); pass --allow-cpu for a smoke test")
    scene = SceneConfig(args.kind, args.size, args.n_objects)
    result = {"device": str(device), "devices": len(jax.devices()), "cpu_threads": os.cpu_count(),
              "scene": f"{args.kind} {args.size} x{args.n_objects}", "mjx": []}
    for backend, batch in itertools.product(args.backends, args.batches):
        engine = GraspEngine(scene, GraspConfig(), seed=0, backend=backend, batch_size=batch)
        ids = np.arange(batch)
        start = time.perf_counter()
        rows = engine.run(ids)
        first = time.perf_counter() - start
        times = []
        for _ in range(args.repeats):
            start = time.perf_counter()
            engine.run(ids)
            times.append(time.perf_counter() - start)
        steps = batch * engine.n_ticks * engine.config.substeps
        entry = dict(backend=backend, batch=batch, first_call_s=first, median_s=statistics.median(times),
                     grasps_per_s=batch / statistics.median(times), steps_per_s=steps / statistics.median(times),
                     success_rate=float(rows["success"].mean()), diverged=int(rows["diverged"].sum()))
        result["mjx"].append(entry)
        print(f"{backend:8s} batch {batch:6d}: first call {first:6.1f} s, {entry['grasps_per_s']:8.3g} grasps/s, "
              f"success {entry['success_rate']:.1%}, diverged {entry['diverged']}", flush=True)
    native = GraspEngine(scene, GraspConfig(), seed=0, backend="native", batch_size=min(args.native_grasps, 256))
    native.run(np.arange(1))
    start = time.perf_counter()
    native.run(np.arange(args.native_grasps))
    result["native_grasps_per_s"] = args.native_grasps / (time.perf_counter() - start)
    best = max(e["grasps_per_s"] for e in result["mjx"])
    result["best_mjx_over_native_here"] = best / result["native_grasps_per_s"]
    result["best_mjx_over_two_core_native"] = best / two_core_native_grasps_per_s()
    print(f"native on {os.cpu_count()} CPU threads: {result['native_grasps_per_s']:.2f} grasps/s")
    print(f"best mjx / native here: {result['best_mjx_over_native_here']:.2f}; "
          f"/ the 2-core machine's native: {result['best_mjx_over_two_core_native']:.1f} (goal 20)")
    save("gpu_mjx", result, show=False)


if __name__ == "__main__":
    main()
