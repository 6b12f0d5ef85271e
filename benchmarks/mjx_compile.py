"""MJX compile time of one scene configuration on this machine, with a cold and then a warm persistent cache.

    python benchmarks/mjx_compile.py [--n-objects 40] [--batch 8]

Each measurement is a fresh process that traces and compiles the grasp rollout
of one batch (jit(...).lower(...).compile(): the persistent cache is filled or
read, nothing runs). The JAX cache lives in a temporary directory that the
first process fills and the second reads. Writes benchmarks/results/mjx_compile.json.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile

from _common import add_scene_args, save

CHILD = """
import json, sys
import numpy as np
from mogx.models.scene import SceneConfig
from mogx.rollout.config import GraspConfig
from mogx.rollout.engine import GraspEngine
kind, size, n, batch = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
engine = GraspEngine(SceneConfig(kind, size, n), GraspConfig(), seed=0, backend="mjx", batch_size=batch)
print(json.dumps(dict(compile_s=engine.physics().compile_seconds(engine.plan(np.arange(batch))))))
"""


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_scene_args(parser)
    parser.add_argument("--batch", type=int, default=8)
    args = parser.parse_args()
    result = {"machine": f"{os.cpu_count()} CPU threads", "scene": f"{args.kind} {args.size} x{args.n_objects}",
              "batch": args.batch}
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, JAX_COMPILATION_CACHE_DIR=cache)
        for run in ("cold_cache", "warm_cache"):
            out = subprocess.run([sys.executable, "-c", CHILD, args.kind, args.size, str(args.n_objects),
                                  str(args.batch)], env=env, check=True, capture_output=True, text=True)
            result[run] = json.loads(out.stdout.strip().splitlines()[-1])
            print(f"{run}: compile {result[run]['compile_s']:.1f} s", flush=True)
    save("mjx_compile", result, show=False)


if __name__ == "__main__":
    main()
