"""A hand's grasps on MJX against MuJoCo C, on a small scene.

    python benchmarks/mjx_hand.py [--hand shadow] [--grasps 2] [--n-objects 8] [--name mjx_hand]
    python benchmarks/mjx_hand.py --hand robotiq3f --hulls --name mjx_hulls_robotiq3f

The same grasp ids of seed 0 on native and mjx (MJX-JAX): their held objects, finger targets and
joint angles after the hold, and the seconds each took (MJX's include its compilation, minutes on a
CPU). --hulls instead: each mesh MJX's collision reads in that scene (its convex hull, as
mogx.rollout.mjx_backend.mesh_hulls gives it): vertices, faces and faces whose normal is not finite
(degenerate faces, which make MJX's contacts NaN). Writes benchmarks/results/NAME.json.
"""

import argparse
import time

import numpy as np
from mujoco import mjx

from _common import command_line, positive_int, result_name, save
from mogx.models import hands
from mogx.models.scene import compile_scene
from mogx.rollout.engine import GraspEngine
from mogx.rollout.mjx_backend import mesh_hulls
from mogx.rollout.settings import kind_configs

SMALL = {"stop_ticks": (5, 12), "hold_s": 0.12, "n_piles": 1, "lift_height_m": 0.06}  # a short grasp


def hulls(scene) -> dict:
    """mesh name -> its hull's vertices, faces and faces without a finite normal, for each mesh MJX collides
    in the scene (mogx.rollout.mjx_backend.mesh_hulls; it skips meshes that can meet nothing)."""
    model = compile_scene(scene)
    out = {name: dict(vertices=v, faces=f, nonfinite_normals=d)
           for name, (v, f, d) in mesh_hulls(model, mjx.put_model(model, impl="jax")).items()}
    for name, row in out.items():
        print(f"{name:28s} {row}")
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--hand", default="shadow", help=f"one of {', '.join(hands.NAMES)}")
    parser.add_argument("--grasps", type=positive_int, default=2)
    parser.add_argument("--n-objects", type=positive_int, default=8)
    parser.add_argument("--name", type=result_name, default="mjx_hand")
    parser.add_argument("--hulls", action="store_true", help="only the scene's collision meshes as MJX reads them")
    args = parser.parse_args()
    try:
        grasp, scene = kind_configs("sphere", "large", {"n_objects": args.n_objects, **SMALL}, hand=args.hand)
    except ValueError as error:
        parser.error(str(error))
    if args.hulls:
        save(args.name, dict(command=command_line("benchmarks/mjx_hand.py"), hand=args.hand, hulls=hulls(scene)))
        return
    rows, seconds = {}, {}
    for backend in ("native", "mjx"):
        start = time.perf_counter()
        engine = GraspEngine(scene, grasp, seed=0, backend=backend, batch_size=args.grasps)
        rows[backend] = engine.run(np.arange(args.grasps))
        seconds[backend] = time.perf_counter() - start
    diff = np.abs(rows["native"]["joint_angles_lifted"] - rows["mjx"]["joint_angles_lifted"])
    result = dict(command=command_line("benchmarks/mjx_hand.py"), hand=args.hand, seconds=seconds,
                  held={b: r["held_count"].tolist() for b, r in rows.items()},
                  same_held=bool(np.array_equal(rows["native"]["held_mask"], rows["mjx"]["held_mask"])),
                  same_finger_targets=bool(np.array_equal(rows["native"]["finger_target_final"],
                                                          rows["mjx"]["finger_target_final"])),
                  joint_angle_diff_median_rad=float(np.median(diff)), joint_angle_diff_max_rad=float(diff.max()),
                  diverged={b: int(r["diverged"].sum()) for b, r in rows.items()})
    save(args.name, result)


if __name__ == "__main__":
    main()
