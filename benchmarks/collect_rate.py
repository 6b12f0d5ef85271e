"""The paper preset's collection rate and where its time goes, for this tree and others side by side.

    python benchmarks/collect_rate.py [--tree OTHER_CHECKOUT ...] [--max-attempts 32] [--profile-attempts 16]
        [--what profile,rate,startup]

For each tree (this one first; another is run with PYTHONPATH=TREE, in this venv), one after another:
- a profile (cProfile) of `python -m mogx.collect --preset paper --attempts N --seed 5`: the wall, the
  share of it stepping in mujoco.batch, the XLA compilations and their time, and the time in
  GraspEngine.controls where a tree has it (the per-tick policy call);
- the rate of `python -m mogx.collect --preset paper --max-attempts M`: grasps/s and successes/s over
  the whole run, and in steady state (between its first and last progress blocks, a minute apart);
- the demo's start-up: the median wall of three `python -m mogx.collect --attempts 1` (the demo preset, one
  grasp: imports, the scene, compilations and one grasp).
The piles are settled before any timing (a first run of each command). Another tree to compare with:
`git worktree add /tmp/mogx-before COMMIT`. Writes benchmarks/results/NAME.json (default collect_rate).
"""

import argparse
import os
import pstats
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _common import command_line, positive_int, result_name, save

ROOT = Path(__file__).resolve().parents[1]
LOG_LINE = re.compile(r"mogx\.collect (\d+):(\d+):(\d+): attempts (\d+) successes (\d+)")


def _collect(tree: Path, args: list, out: Path, profile: Path | None = None, quiet: bool = True,
             preset: str = "paper"):
    """(wall s, stderr) of `python -m mogx.collect --preset PRESET ARGS` on the tree."""
    env = {**os.environ, "PYTHONPATH": str(tree), "JAX_PLATFORMS": "cpu"}
    prefix = [sys.executable] + (["-m", "cProfile", "-o", str(profile)] if profile else [])
    command = prefix + ["-m", "mogx.collect", "--preset", preset, *args, "--out", str(out), "--overwrite"]
    start = time.perf_counter()
    result = subprocess.run(command + (["--quiet"] if quiet else []), env=env, cwd=tree, capture_output=True,
                            text=True, check=True)
    return time.perf_counter() - start, result.stderr


def _profile_figures(path: Path) -> dict:
    stats = pstats.Stats(str(path))
    total = stats.total_tt
    by = lambda test: [(key, value) for key, value in stats.stats.items() if test(key)]
    stepping = sum(v[2] for _, v in by(lambda k: k[2] == "<built-in method mujoco._batch.step>"))
    compiles = by(lambda k: k[2] == "backend_compile_and_load" or k[2] == "backend_compile")
    controls = by(lambda k: k[2] == "controls" and k[0].endswith("engine.py"))
    return dict(wall_s=total, stepping_s=stepping, stepping_share=stepping / total,
                compilations=sum(v[1] for _, v in compiles), compile_s=sum(v[3] for _, v in compiles),
                controls_calls=sum(v[1] for _, v in controls), controls_s=sum(v[3] for _, v in controls))


def _rate(tree: Path, max_attempts: int, out: Path) -> dict:
    import h5py

    wall, log = _collect(tree, ["--max-attempts", str(max_attempts)], out, quiet=False)
    with h5py.File(out / "grasps.h5", "r") as f:
        attempts, successes = len(f["success"]), int(f["success"][()].sum())
    blocks = [(int(h) * 3600 + int(m) * 60 + int(s), int(a), int(n)) for h, m, s, a, n in LOG_LINE.findall(log)]
    steady = {}
    if len(blocks) >= 2:
        (t0, a0, s0), (t1, a1, s1) = blocks[0], blocks[-1]
        steady = dict(steady_grasps_per_s=(a1 - a0) / (t1 - t0), steady_successes_per_s=(s1 - s0) / (t1 - t0),
                      steady_span_s=t1 - t0)
    return dict(wall_s=wall, attempts=attempts, successes=successes, grasps_per_s=attempts / wall,
                successes_per_s=successes / wall, **steady)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--tree", action="append", default=[], help="another checkout to measure beside this one")
    parser.add_argument("--max-attempts", type=positive_int, default=32)
    parser.add_argument("--profile-attempts", type=positive_int, default=16)
    parser.add_argument("--what", default="profile,rate,startup", help="which figures: profile, rate, startup")
    parser.add_argument("--name", type=result_name, default="collect_rate")
    args = parser.parse_args()
    what = args.what.split(",")
    if not set(what) <= {"profile", "rate", "startup"}:
        parser.error(f"--what {args.what!r}: valid figures are profile, rate, startup")
    trees = [ROOT] + [Path(t).resolve() for t in args.tree]
    for tree in trees:
        if not (tree / "mogx" / "collect").is_dir():
            parser.error(f"--tree {tree} is not a mogx checkout")
    result = dict(command=command_line("benchmarks/collect_rate.py"), trees={})
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for tree in trees:  # the piles, and anything else a first run does once per machine
            _collect(tree, ["--attempts", "1", "--seed", "5"], tmp / "warm")
            _collect(tree, ["--attempts", "1"], tmp / "warm")
            _collect(tree, ["--attempts", "1"], tmp / "warm_demo", preset="demo")
        for i, tree in enumerate(trees):
            commit = subprocess.run(["git", "-C", str(tree), "rev-parse", "--short", "HEAD"], capture_output=True,
                                    text=True).stdout.strip()
            entry = result["trees"][str(tree)] = dict(commit=commit)
            if "profile" in what:
                _collect(tree, ["--attempts", str(args.profile_attempts), "--seed", "5"], tmp / f"profiled{i}",
                         profile=tmp / f"profile{i}.out")
                p = entry["profile"] = _profile_figures(tmp / f"profile{i}.out")
                print(f"{tree} ({commit}): profile {p['wall_s']:.0f} s, stepping {p['stepping_share']:.0%}, "
                      f"{p['compilations']} compilations {p['compile_s']:.0f} s, controls {p['controls_calls']} "
                      f"calls {p['controls_s']:.0f} s", flush=True)
            if "rate" in what:
                r = entry["rate"] = _rate(tree, args.max_attempts, tmp / f"rate{i}")
                print(f"{tree} ({commit}): paper --max-attempts {args.max_attempts}: {r['grasps_per_s']:.2f} "
                      f"grasps/s {r['successes_per_s']:.3f} successes/s, steady "
                      f"{r.get('steady_grasps_per_s', float('nan')):.2f} grasps/s "
                      f"{r.get('steady_successes_per_s', float('nan')):.3f} successes/s", flush=True)
            if "startup" in what:
                walls = [_collect(tree, ["--attempts", "1"], tmp / f"demo{i}_{k}", preset="demo")[0] for k in range(3)]
                entry["demo_startup_s"] = dict(median=statistics.median(walls), runs=walls)
                print(f"{tree} ({commit}): demo start-up and one grasp, median of 3: "
                      f"{statistics.median(walls):.1f} s", flush=True)
    save(args.name, result, show=False)


if __name__ == "__main__":
    main()
