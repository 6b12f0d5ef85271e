"""Physics levers: grasps/s against outcome, the same grasp ids under each setting, side by side in one run.

    python benchmarks/physics_levers.py [--grasps 64] [--kind sphere --size large] [--levers baseline,sleep,...]
                                        [--name physics_levers]

Each lever changes one thing from the defaults (solver iterations, timestep,
MuJoCo's sleeping of bodies at rest, ...). For each: grasps/s, success rate,
mean held count, and the paired change in outcome against the baseline on the
same ids (grasps whose success flipped), so a speed-up that shifts the physics
shows. Writes benchmarks/results/physics_levers.json.
"""

import argparse
import dataclasses
import time

import mujoco
import numpy as np

from _common import add_scene_args, positive_int, result_name, save
from mogx.models.scene import SceneConfig
from mogx.rollout.config import GraspConfig
from mogx.rollout.engine import GraspEngine


def _opt(**fields):
    def apply(model):
        for name, value in fields.items():
            setattr(model.opt, name, value)
    return apply


def _sleep(model):
    model.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_SLEEP


# name -> (GraspConfig changes, model change)
LEVERS = {
    "baseline": ({}, None),
    "iterations_20": ({}, _opt(iterations=20, ls_iterations=20)),
    "tolerance_1e-6": ({}, _opt(tolerance=1e-6)),
    "sleep": ({}, _sleep),
    "elliptic_cones": ({}, _opt(cone=mujoco.mjtCone.mjCONE_ELLIPTIC)),
    "timestep_4ms": ({"timestep_s": 0.004}, None),
    "timestep_4ms_iterations_20": ({"timestep_s": 0.004}, _opt(iterations=20, ls_iterations=20)),
    "solver_cg": ({}, _opt(solver=mujoco.mjtSolver.mjSOL_CG)),
    "solver_pgs": ({}, _opt(solver=mujoco.mjtSolver.mjSOL_PGS)),
    "no_early_end": ({"early_end": False}, None),  # every grasp runs its whole lift and hold
}


def run_lever(name, scene, ids, batch):
    config_changes, model_change = LEVERS[name]
    engine = GraspEngine(scene, dataclasses.replace(GraspConfig(), **config_changes), seed=0, backend="native",
                         batch_size=batch)
    if model_change is not None:
        model_change(engine.model)
    start = time.perf_counter()
    rows = engine.run(ids)
    seconds = time.perf_counter() - start
    steps = int(rows["n_ticks"].sum()) * engine.config.substeps
    return rows, seconds, steps


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--grasps", type=positive_int, default=64)
    add_scene_args(parser)
    parser.add_argument("--batch", type=positive_int, default=64)
    parser.add_argument("--levers", default=",".join(LEVERS))
    parser.add_argument("--name", type=result_name, default="physics_levers", help="results file: benchmarks/results/NAME.json")
    parser.add_argument("--repeats", type=positive_int, default=1, help="run the levers this many times, interleaved; "
                        "timings are medians (outcomes are deterministic)")
    args = parser.parse_args()
    scene = SceneConfig(args.kind, args.size, args.n_objects)
    ids = np.arange(args.grasps)
    names = args.levers.split(",")
    for name in names:
        if name not in LEVERS:
            parser.error(f"unknown lever {name!r}; valid levers: {', '.join(LEVERS)}")
    runs = {name: [] for name in names}
    for _ in range(args.repeats):  # interleaved, so that the machine's drift hits every lever alike
        for name in names:
            runs[name].append(run_lever(name, scene, ids, args.batch))
    table, base = {}, None
    for name in names:
        rows, _, steps = runs[name][0]
        seconds = float(np.median([r[1] for r in runs[name]]))
        base = rows if base is None else base
        flipped = int((rows["success"] != base["success"]).sum())
        entry = dict(grasps_per_s=args.grasps / seconds, physics_steps_per_s=steps / seconds,
            success_rate=float(rows["success"].mean()), mean_held=float(rows["held_count"].mean()),
            held_hist=np.bincount(rows["held_count"], minlength=6).tolist(), diverged=int(rows["diverged"].sum()),
            thrown_out=int(rows["thrown_count"].sum()), success_flipped_vs_first=flipped, seconds=seconds,
            physics_steps=steps, repeats=args.repeats)
        table[name] = entry
        print(f"{name:28s} {entry['grasps_per_s']:5.2f} grasps/s  success {entry['success_rate']:6.1%}  "
              f"mean held {entry['mean_held']:.2f}  held {entry['held_hist']}  flipped {flipped}/{args.grasps}  "
              f"steps {steps}  diverged {entry['diverged']}", flush=True)
    save(args.name, dict(kind=args.kind, size=args.size, n_objects=args.n_objects, grasps=args.grasps,
                                batch=args.batch, levers=table), show=False)


if __name__ == "__main__":
    main()
