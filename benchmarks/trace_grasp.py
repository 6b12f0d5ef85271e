"""One grasp tick by tick: where the wrist stalls, how the fingers close, what touches the hand.

    python benchmarks/trace_grasp.py --kind cuboid --size large --grasp-id 1 [--hand barrett] [--set NAME=VALUE ...]
                                     [--every 5] [--render DIR]

Steps the grasp on one MjData exactly as native does (the same plan, controls and
substeps), and prints every --every ticks: the wrist's height and target, the
first and last flexion joint of each finger, the motor targets, how many objects touch the hand and how
many lie inside the claw (between the palm and the fingertips); at the end, the deepest
contact on the hand over every physics step, and the ticks the hand touched the bin's walls.
At the closing's last tick it lists each object touching the hand: the hand parts it
touches (evaluate's contact parts, the hand's Hand.part_names) and its place in the palm frame. With --render,
pictures of the closing's start and end and of the lift go to DIR (MUJOCO_GL=osmesa
without a display). For reading what stops a grasp; no figure depends on it being fast.
"""

import argparse
from pathlib import Path

import mujoco
import numpy as np

from _common import add_scene_args, positive_int, step_grasp
from mogx.models import hands
from mogx.models.hand import HAND_BIT
from mogx.models.scene import BIN_WALL_PREFIX
from mogx.rollout.engine import GraspEngine
from mogx.rollout.evaluate import evaluate, hand_contacts
from mogx.rollout.settings import kind_configs, parse_settings


def touching_parts(model, data, layout, hand) -> dict[int, list[str]]:
    """Object index -> names of the hand parts it touches now (evaluate's contact parts)."""
    contact_parts = hand_contacts(model, data, layout)[0]
    return {int(i): [hand.part_names[p] for p in np.flatnonzero(contact_parts[i])]
            for i in np.flatnonzero(contact_parts.any(1))}


def inside_claw(data, layout, tip_sites, palm_face_m: float) -> int:
    """Objects whose centre lies inside the claw: between the palm's face and the fingertips'
    depth, and closer to the palm axis than the farthest fingertip (palm frame)."""
    palm_rot, palm_pos = data.xmat[layout.palm_body].reshape(3, 3), data.xpos[layout.palm_body]
    local = lambda points: (points - palm_pos) @ palm_rot
    objects, tips = local(data.xpos[layout.object_bodies]), local(data.site_xpos[tip_sites])
    within = np.hypot(objects[:, 0], objects[:, 1]) < np.hypot(tips[:, 0], tips[:, 1]).max()
    return int((within & (objects[:, 2] > palm_face_m) & (objects[:, 2] < tips[:, 2].max())).sum())


def deepest_hand_contact_m(data, hand_geom) -> float:
    """The deepest penetration (m, >= 0) among the contacts that involve the hand now."""
    contacts = data.contact[: data.ncon]
    on_hand = hand_geom[contacts.geom1] | hand_geom[contacts.geom2]
    return float(max(0.0, -contacts.dist[on_hand].min())) if on_hand.any() else 0.0


def touches_walls(data, hand_geom, wall_geom) -> bool:
    """Whether a hand geom touches a wall of the bin now."""
    contacts = data.contact[: data.ncon]
    return bool(((hand_geom[contacts.geom1] & wall_geom[contacts.geom2]) |
                 (hand_geom[contacts.geom2] & wall_geom[contacts.geom1])).any())


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_scene_args(parser)
    parser.add_argument("--hand", default=hands.DEFAULT, help=f"one of {', '.join(hands.NAMES)}")
    parser.add_argument("--grasp-id", type=int, default=0)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE")
    parser.add_argument("--every", type=positive_int, default=5, help="print every N ticks")
    parser.add_argument("--render", metavar="DIR", help="write pictures of the key ticks here")
    args = parser.parse_args()
    try:
        hand = hands.hand(args.hand)
        grasp, scene = kind_configs(args.kind, args.size, n_objects=args.n_objects, settings=parse_settings(args.set),
                                    hand=args.hand)
        if args.grasp_id < 0:
            raise ValueError(f"--grasp-id must be a non-negative integer, got {args.grasp_id}")
    except ValueError as error:
        parser.error(str(error))
    engine = GraspEngine(scene, grasp, seed=args.seed, backend="native", batch_size=1)
    model, layout = engine.model, engine.layout
    planned = engine.plan([args.grasp_id])
    plan, schedule = planned.plan, planned.schedule
    at = lambda field: int(schedule[field][0])
    print(f"grasp {args.grasp_id}: spread {plan['spread_rad'][0]:.2f} rad, pile top {engine.pile_top[plan['pile'][0]]:.3f} m, "
          f"wrist goal {schedule['goal_z'][0]:.3f} m, closing ticks {at('t_descend')}-{at('t_close_end')}, end {at('t_end')}")
    tip_sites = [model.site(name).id for name in hand.reach_sites]
    first_joints, last_joints = ([f.flex_joints[i] for f in hand.fingers] for i in (0, -1))
    qadr = lambda joints: [model.joint(j).qposadr[0] for j in joints]
    hand_geom = model.geom_contype == HAND_BIT
    wall_geom = np.array([model.geom(g).name.startswith(BIN_WALL_PREFIX) for g in range(model.ngeom)])
    deepest_m, wall_ticks = 0.0, 0
    key_ticks = {at("t_descend"): "closing_start", at("t_close_end") - 1: "closing_end", at("t_close_end") + 8: "lifting"}
    for tick, substep, data, wrist, target in step_grasp(engine, planned):
        deepest_m = max(deepest_m, deepest_hand_contact_m(data, hand_geom))  # every step, to find the deepest
        if substep < grasp.substeps - 1:
            continue
        wall_ticks += touches_walls(data, hand_geom, wall_geom)
        touching = touching_parts(model, data, layout, hand)
        if tick % args.every == 0 or tick in key_ticks:
            print(f"tick {tick:3d}  wrist z {data.qpos[layout.wrist_qpos[2]]:.3f} (target {wrist[2]:.3f})  "
                  f"first {np.round(data.qpos[qadr(first_joints)], 2)}  last {np.round(data.qpos[qadr(last_joints)], 2)}  "
                  f"motor targets {np.round(target, 2)}  objects touching the hand {len(touching)}, "
                  f"inside the claw {inside_claw(data, layout, tip_sites, hand.palm_face_m)}")
        if tick == at("t_close_end") - 1:
            palm_rot, palm_pos = data.xmat[layout.palm_body].reshape(3, 3), data.xpos[layout.palm_body]
            for obj, parts in sorted(touching.items()):
                local = palm_rot.T @ (data.xpos[layout.object_bodies[obj]] - palm_pos)
                print(f"    object {obj:3d} on {', '.join(parts):24s} {np.hypot(*local[:2]) * 100:5.1f} cm off the palm axis, "
                      f"{(local[2] - hand.palm_face_m) * 100:5.1f} cm below the palm's face")
        if args.render and tick in key_ticks:
            from mogx.models.render import look_at, render_rgb, save_png

            Path(args.render).mkdir(parents=True, exist_ok=True)
            camera = look_at(data.xpos[layout.palm_body] - [0, 0, 0.08], 0.45, 90, -10)
            save_png(render_rgb(model, data, 640, 480, camera), Path(args.render) / f"{key_ticks[tick]}.png")
    mujoco.mj_forward(model, data)
    outcome = evaluate(model, data, layout, grasp, engine.pile_outside[plan["pile"][0]])
    print(f"held {outcome['held_count']}, thrown {outcome['thrown_count']}; "
          f"the deepest contact on the hand during the grasp: {deepest_m * 1000:.1f} mm; "
          f"the hand touched the bin's walls at the end of {wall_ticks} of {at('t_end')} ticks")


if __name__ == "__main__":
    main()
