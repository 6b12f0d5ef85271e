"""The wrist carriage every hand is mounted on: it stands in for the paper's UR5e.

A Cartesian wrist (x, y, z, yaw) under force-bounded position servos: the arm's kinematics do
not change the grasp, its force limit does. Its joints and actuators share names: the hand's
`wrist_prefix` + wrist_x, wrist_y, wrist_z, wrist_yaw.
"""

import mujoco
import numpy as np

AXES = ("wrist_x", "wrist_y", "wrist_z", "wrist_yaw")
LINK_MASS_KG = 1.0  # the arm's last link, as the servos feel it
KP_N_PER_M = 2000.0
KV_N_S_PER_M = 130.0  # about critical for the 2.2 kg carriage and BarrettHand
FORCE_LIMIT_N = 25.0
# Downwards, beyond the weight the arm carries: a guarded move's contact threshold, well under
# a UR5e's default 150 N protective force limit. 20 N rather than 8 N: measured, twice the
# two-object grasps on large spheres (docs/journal.md, "How the defaults were chosen").
PUSH_LIMIT_N = 20.0
# A firmer push, for small pointed objects that a light hand only stands on: 3 x 2 kg, the BarrettHand's rated
# active load at each of its three fingertips ([BH-WIKI]), within a UR5e's 150 N protective stop
# (mogx.models.kinds gives it to the Barrett's small pointed kinds, the other hands' descriptions to theirs)
FIRM_PUSH_N = 3 * 2.0 * 9.81
YAW_KP = 50.0
YAW_KV = 2.0
YAW_TORQUE_LIMIT_NM = 5.0


def joint_names(prefix: str) -> tuple[str, ...]:
    """The carriage's joints (and actuators), x, y, z, yaw."""
    return tuple(prefix + axis for axis in AXES)


def add_inertia_only(body, mass_kg: float, radius_m: float) -> None:
    """A sphere that only carries mass: no collisions, hidden (group 5)."""
    body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[radius_m, 0, 0], mass=mass_kg, contype=0,
                  conaffinity=0, group=5, rgba=(0, 0, 0, 0))


def add_wrist(spec: mujoco.MjSpec, prefix: str, push_limit_n: float = PUSH_LIMIT_N):
    """Adds the carriage at the world origin and returns its body, on which a hand is mounted;
    `push_limit_n`: the most the arm pushes down, beyond the hand's weight."""
    wrist = spec.worldbody.add_body(name=prefix + "wrist", pos=[0, 0, 0], gravcomp=1.0)
    add_inertia_only(wrist, mass_kg=LINK_MASS_KG, radius_m=0.05)
    names = joint_names(prefix)
    for name, axis in zip(names[:3], np.eye(3)):
        wrist.add_joint(name=name, type=mujoco.mjtJoint.mjJNT_SLIDE, axis=axis)
    wrist.add_joint(name=names[3], type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, 1])
    # PD servos whose damping counts against the force limit, as in an arm's controller
    # pushing down into a pile the arm gives way early (a UR5e's force stop); lifting it may pull harder
    xy = (-FORCE_LIMIT_N, FORCE_LIMIT_N)
    yaw = (-YAW_TORQUE_LIMIT_NM, YAW_TORQUE_LIMIT_NM)
    force_ranges = (xy, xy, (-push_limit_n, FORCE_LIMIT_N), yaw)
    for name, kp, kv, force_range in zip(names, (KP_N_PER_M,) * 3 + (YAW_KP,), (KV_N_S_PER_M,) * 3 + (YAW_KV,),
                                         force_ranges):
        act = spec.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.set_to_position(kp=kp, kv=kv)
        act.forcerange, act.forcelimited = force_range, True
    return wrist
