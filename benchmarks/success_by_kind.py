"""Success rate and held-count distribution for every object kind and size, on the defaults.

    python benchmarks/success_by_kind.py [--grasps 48] [--kinds sphere,cone]

Prints one line per kind and size and writes benchmarks/results/success_by_kind.json.
"""

import argparse
import time

import numpy as np

from _common import save
from mogx.models.objects import OBJECT_KINDS, sizes_of
from mogx.models.scene import SceneConfig
from mogx.rollout.config import GraspConfig
from mogx.rollout.engine import GraspEngine


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--grasps", type=int, default=48)
    parser.add_argument("--kinds", default=",".join(OBJECT_KINDS))
    parser.add_argument("--batch", type=int, default=48)
    args = parser.parse_args()
    table = {}
    for kind in args.kinds.split(","):
        for size in sizes_of(kind):
            engine = GraspEngine(SceneConfig(kind, size), GraspConfig(), seed=0, backend="native",
                                 batch_size=args.batch)
            start = time.perf_counter()
            rows = engine.run(np.arange(args.grasps))
            seconds = time.perf_counter() - start
            counts = np.bincount(rows["held_count"], minlength=6)
            entry = {"grasps": args.grasps, "success_rate": float(rows["success"].mean()),
                     "held_count_histogram": counts.tolist(), "diverged": int(rows["diverged"].sum()),
                     "grasps_throwing_out": int((rows["thrown_count"] > 0).sum()),
                     "objects_thrown_out": int(rows["thrown_count"].sum()),
                     "grasps_per_s": args.grasps / seconds}
            table[f"{kind}/{size}"] = entry
            print(f"{kind:20s} {size:6s} success {entry['success_rate']:6.1%}  held 0..: {counts.tolist()}  "
                  f"diverged {entry['diverged']}  thrown out {entry['objects_thrown_out']}  {entry['grasps_per_s']:.2f} grasps/s", flush=True)
            save("success_by_kind", table, show=False)
    # the paper preset's projection: 1,191 successes per kind and size at the measured rates
    goal = 1191
    hours = {k: goal / (e["success_rate"] * e["grasps_per_s"]) / 3600 if e["success_rate"] else float("inf")
             for k, e in table.items()}
    never = [k for k, h in hours.items() if h == float("inf")]
    print(f"projected time for {goal} successes each: {sum(h for h in hours.values() if h < float('inf')):.1f} h "
          f"for the {len(hours) - len(never)} kinds and sizes with any success; never for {len(never)}: "
          f"{', '.join(never)}")


if __name__ == "__main__":
    main()
