"""A hand's grasps on MJX against MuJoCo C, on a small scene.

    python benchmarks/mjx_hand.py [--hand shadow] [--grasps 2] [--n-objects 8] [--name mjx_hand]
    python benchmarks/mjx_hand.py --hand robotiq3f --hulls --name mjx_hulls_robotiq3f

The same grasp ids of seed 0 on native and mjx (MJX-JAX): their held objects, finger targets and
joint angles after the hold, and the seconds each took (MJX's include its compilation, minutes on a
CPU). --hulls instead: each collision mesh of the hand as MJX's collision reads it (its convex hull,
mujoco.mjx._src.mesh.convex): vertices, faces and faces whose normal is not finite (degenerate faces,
which make MJX's contacts NaN). Writes benchmarks/results/NAME.json.
"""

import argparse
import time

import mujoco
import numpy as np

from _common import command_line, positive_int, result_name, save
from mogx.models import hands
from mogx.models.hand_kinematics import hand_alone
from mogx.rollout.engine import GraspEngine
from mogx.rollout.settings import kind_configs

SMALL = {"stop_ticks": (5, 12), "hold_s": 0.12, "n_piles": 1, "lift_height_m": 0.06}  # a short grasp


def hulls(hand: str) -> dict:
    """mesh name -> (hull vertices, faces, faces with a non-finite normal) of each mesh a hand geom collides with."""
    from mujoco.mjx._src import mesh as mjx_mesh  # MJX's own preprocessing of a mesh for its collision

    model = hand_alone(hands.hand(hand).name)
    meshes = sorted({int(model.geom_dataid[g]) for g in range(model.ngeom)
                     if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH and model.geom_contype[g]})
    out = {}
    for i in meshes:
        convex = mjx_mesh.convex(model, i)
        normals = np.asarray(convex.face_normal)
        out[model.mesh(i).name] = dict(vertices=int(convex.vert.shape[0]), faces=int(normals.shape[0]),
                                       nonfinite_normals=int((~np.isfinite(normals)).any(1).sum()))
        print(f"{model.mesh(i).name:28s} {out[model.mesh(i).name]}")
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--hand", default="shadow", help=f"one of {', '.join(hands.NAMES)}")
    parser.add_argument("--grasps", type=positive_int, default=2)
    parser.add_argument("--n-objects", type=positive_int, default=8)
    parser.add_argument("--name", type=result_name, default="mjx_hand")
    parser.add_argument("--hulls", action="store_true", help="only the hand's collision meshes as MJX reads them")
    args = parser.parse_args()
    if args.hulls:
        try:
            save(args.name, dict(command=command_line("benchmarks/mjx_hand.py"), hand=args.hand, hulls=hulls(args.hand)))
        except ValueError as error:
            parser.error(str(error))
        return
    try:
        grasp, scene = kind_configs("sphere", "large", {"n_objects": args.n_objects, **SMALL}, hand=args.hand)
    except ValueError as error:
        parser.error(str(error))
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
