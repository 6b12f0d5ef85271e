"""What a finished grasp holds, and how: from one MjData after the hold (numpy).

An object is thrown out when, not held, its centre is outside the bin's inner
square (on the floor around the bin, or on a wall's top) and was inside it when
the grasp started (a settled pile may have left one on a wall's top already).

An object is held when, after the hold, its centre is above the bin's rim by
`held_margin_m`, within `held_radius_m` of the palm, it moves with the hand
(relative speed under HELD_SPEED_M_S), so a falling object is not counted, and
the hand carries it: it touches the hand, or touches an object that is held. So
the top of a heap that stands above the rim, near the hand but off it, is not held
("the hand holds two or more objects in the air", the paper's success).

Contact parts are bits of `contact_parts` (one uint16 per object):
  bit 0            palm
  bit 1 + 4(k-1)   finger k, palmar face of the proximal link
  bit 2 + 4(k-1)   finger k, palmar face of the distal link
  bit 3 + 4(k-1)   finger k, fingertip (last TIP_LENGTH_M of the distal link)
  bit 4 + 4(k-1)   finger k, side of a link (the scissors surface)
  bit 13           any other hand surface (knuckles, backs of the links)

Forces (`mj_contactForce`, the normal component, N), read at the same moment as
the contacts and `joint_angles_lifted` (after the hold: the grasp as lifted,
which is what the paper's authors looked at): `hand_force_n[i, p]` sums the
normal force of held object i's contacts on hand part p (PART_NAMES order, the
bits above), `object_force_n[i, j]` that between held objects i and j.
"""

import mujoco
import numpy as np

from mogx.models import barrett_constants as bh
from mogx.rollout.config import GraspConfig
from mogx.rollout.scene_state import SceneLayout, outside_bin

HELD_SPEED_M_S = 0.2
TIP_LENGTH_M = 0.015
PALM, OTHER = 0, 13
PART_NAMES = ["palm"] + [f"f{k}_{p}" for k in bh.FINGERS for p in ("proximal", "distal", "tip", "side")] + ["other"]


def finger_bit(k: int, part: str) -> int:
    return 1 + 4 * (k - 1) + ("proximal", "distal", "tip", "side").index(part)


def hand_geom_parts(model: mujoco.MjModel) -> dict[int, tuple[str, int]]:
    """Hand geom id -> ('palm' | 'proximal' | 'distal' | 'other', finger)."""
    parts = {model.geom(bh.PALM_GEOM).id: ("palm", 0)}
    for k in bh.FINGERS:
        parts[model.geom(bh.link_geom(k, "proximal")).id] = ("proximal", k)
        parts[model.geom(bh.link_geom(k, "distal")).id] = ("distal", k)
        parts[model.geom(bh.link_geom(k, "knuckle")).id] = ("other", k)
    return parts


def _contact_bit(model, data, contact, geom: int, kind: str, k: int) -> int:
    if kind == "palm":
        return PALM
    if kind == "other":
        return OTHER
    # the contact point and normal in the link's frame: x along, y palmar, z across
    body = model.geom_bodyid[geom]
    rot = data.xmat[body].reshape(3, 3)
    local = rot.T @ (contact.pos - data.xpos[body])
    normal = np.abs(rot.T @ contact.frame[:3])
    if normal[2] > max(normal[0], normal[1]):
        return finger_bit(k, "side")
    if local[1] < (bh.D3_M - bh.DISTAL_HALF_THICK_M if kind == "distal" else 0.0):
        return OTHER  # the back of the link
    if kind == "distal" and local[0] > bh.A3_M - TIP_LENGTH_M:
        return finger_bit(k, "tip")
    return finger_bit(k, kind)


def carried_by_hand(in_air: np.ndarray, touches_hand: np.ndarray, touching: np.ndarray) -> np.ndarray:
    """Objects in the air that the hand carries: touching it, or touching one it carries, transitively."""
    held = in_air & touches_hand
    while True:
        grown = held | (in_air & touching[:, held].any(axis=1))
        if (grown == held).all():
            return held
        held = grown


def hand_contacts(model: mujoco.MjModel, data: mujoco.MjData, layout: SceneLayout):
    """What touches what, now, for every object (held or not): (contact_parts (n,) uint16 bits of the
    hand parts it touches, touching (n, n) bool between objects, hand_force (n, parts) and
    object_force (n, n): summed normal forces in N, from mj_contactForce)."""
    n = layout.n_objects
    body_to_obj = {int(b): i for i, b in enumerate(layout.object_bodies)}
    hand_parts = hand_geom_parts(model)
    contact_parts = np.zeros(n, np.uint16)
    touching = np.zeros((n, n), bool)
    hand_force = np.zeros((n, len(PART_NAMES)))
    object_force = np.zeros((n, n))
    wrench = np.zeros(6)
    for ci, c in enumerate(data.contact[: data.ncon]):
        o1, o2 = (body_to_obj.get(int(model.geom_bodyid[g])) for g in (c.geom1, c.geom2))
        if o1 is None and o2 is None:
            continue
        mujoco.mj_contactForce(model, data, ci, wrench)
        normal_n = max(float(wrench[0]), 0.0)  # the contact frame's first axis is the normal
        if o1 is not None and o2 is not None:
            touching[o1, o2] = touching[o2, o1] = True
            object_force[o1, o2] += normal_n
            object_force[o2, o1] += normal_n
            continue
        for obj, geom in ((o1, c.geom2), (o2, c.geom1)):
            if obj is not None and int(geom) in hand_parts:
                kind, k = hand_parts[int(geom)]
                bit = _contact_bit(model, data, c, int(geom), kind, k)
                contact_parts[obj] |= np.uint16(1 << bit)
                hand_force[obj, bit] += normal_n
    return contact_parts, touching, hand_force, object_force


def evaluate(model: mujoco.MjModel, data: mujoco.MjData, layout: SceneLayout, config: GraspConfig,
             outside_at_start: np.ndarray | None = None) -> dict:
    """Outcome fields of one grasp from its final state (mj_forward must have run);
    outside_at_start: per object, outside the bin when the grasp started (default: none was)."""
    n = layout.n_objects
    pos = data.xpos[layout.object_bodies]
    obj_vel = data.qvel[layout.object_dof].reshape(n, 6)[:, :3]
    hand_vel = data.qvel[layout.wrist_dof[:3]]
    palm_pos, palm_rot = data.xpos[layout.palm_body], data.xmat[layout.palm_body].reshape(3, 3)
    in_air = ((pos[:, 2] > layout.rim_z + config.held_margin_m)
              & (np.linalg.norm(pos - palm_pos, axis=1) < config.held_radius_m)
              & (np.linalg.norm(obj_vel - hand_vel, axis=1) < HELD_SPEED_M_S))
    contact_parts, touching, hand_force, object_force = hand_contacts(model, data, layout)
    held = carried_by_hand(in_air, contact_parts != 0, touching)
    thrown_out = ~held & outside_bin(layout, pos)
    if outside_at_start is not None:
        thrown_out &= ~outside_at_start
    held_touching = touching & held[:, None] & held[None, :]
    # a held object's pose in the palm frame (bh_palm: origin at the wrist plane, z towards the fingers)
    palm_quat = np.zeros(4)
    mujoco.mju_mat2Quat(palm_quat, palm_rot.ravel())
    inv = np.zeros(4)
    mujoco.mju_negQuat(inv, palm_quat)
    poses = np.full((n, 7), np.nan)
    quats = data.xquat[layout.object_bodies]
    for i in np.flatnonzero(held):
        poses[i, :3] = palm_rot.T @ (pos[i] - palm_pos)
        mujoco.mju_mulQuat(poses[i, 3:], inv, quats[i])
    strain = data.sensordata[layout.strain_adr][:, 2]  # about the distal joint axis (site z)
    held_count = int(held.sum())
    return dict(
        held_mask=held, held_count=held_count, success=held_count >= 2, thrown_count=int(thrown_out.sum()),
        joint_angles_lifted=data.qpos[layout.hand_qpos].copy(),
        strain_gauge=strain.copy(), tactile=data.sensordata[layout.tactile_adr].copy(),
        contact_parts=np.where(held, contact_parts, 0).astype(np.uint16),
        held_contacts=held_touching,
        hand_force_n=np.where(held[:, None], hand_force, 0.0).astype(np.float32),
        object_force_n=np.where(held_touching, object_force, 0.0).astype(np.float32),
        held_pose_palm=poses,
    )
