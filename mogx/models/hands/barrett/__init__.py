"""The BarrettHand BH8-282 as an MjSpec, from the published D-H numbers.

Frames follow the Barrett D-H table (Craig's modified convention, see
`barrett_constants`): in the palm frame z points from the wrist to the fingers,
F1 and F2 sit at x = -/+Aw on the -y side, F3 opposite on +y. A finger's link
frame has x along the link and y on its palmar (grasping) side; positive
flexion turns x towards y.

Drive, as on the real hand: one motor per finger is a small rotor joint
(`bh_fk_motor`) under a force-bounded position servo. The distal joint is geared
to it at 1/3 (a joint equality). The proximal joint is coupled to it through the
TorqueSwitch, modelled as what it is, a slip clutch: Coulomb friction on the
tendon `motor - proximal`, breaking away at `BREAKAWAY_NM`. A free finger
therefore closes with distal = proximal / 3; a blocked proximal slips while the
distal keeps closing; a blocked distal stalls the motor (bounded torque).

The hand is mounted on the wrist carriage (mogx/models/wrist.py), palm down.
"""

import mujoco
import numpy as np

from mogx.models.hands.barrett import barrett_constants as bh
from mogx.models.hand import HAND_COLLISION, Finger, Hand, Link, Opposition
from mogx.models.wrist import add_inertia_only

HAND_RGBA = (0.35, 0.35, 0.38, 1.0)
PAD_RGBA = (0.9, 0.5, 0.1, 0.25)


def _quat_z(angle_rad: float) -> np.ndarray:
    return np.array([np.cos(angle_rad / 2), 0.0, 0.0, np.sin(angle_rad / 2)])


def _quat_x(angle_rad: float) -> np.ndarray:
    return np.array([np.cos(angle_rad / 2), np.sin(angle_rad / 2), 0.0, 0.0])


def _poly(c0: float, c1: float) -> list[float]:
    """Joint-equality data: joint1 = c0 + c1 * joint2."""
    return [c0, c1] + [0.0] * 10


def _add_link_box(body, name: str, center, half, mass_kg: float) -> None:
    body.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_BOX, pos=center, size=half,
                  rgba=HAND_RGBA, mass=mass_kg, **HAND_COLLISION)


def _add_tactile_grid(spec, body, pad: str, center, axis_u, axis_v, extent_u, extent_v, normal):
    """24 touch cells (4 x 6) over a pad surface; each cell a thin box site."""
    nu, nv = bh.TACTILE_GRID
    axis_u, axis_v, normal = (np.asarray(a, float) for a in (axis_u, axis_v, normal))
    half = np.abs(axis_u) * extent_u / (2 * nu) + np.abs(axis_v) * extent_v / (2 * nv) + np.abs(normal) * 0.004
    for i in range(nu):
        for j in range(nv):
            offset = (-extent_u / 2 + (i + 0.5) * extent_u / nu) * axis_u + (-extent_v / 2 + (j + 0.5) * extent_v / nv) * axis_v
            name = f"{bh.TACTILE_PREFIX}{pad}_{i * nv + j:02d}"
            body.add_site(name=name, type=mujoco.mjtGeom.mjGEOM_BOX, pos=np.asarray(center) + offset,
                          size=half, rgba=PAD_RGBA, group=4)
            spec.add_sensor(name=name, type=mujoco.mjtSensor.mjSENS_TOUCH, objtype=mujoco.mjtObj.mjOBJ_SITE, objname=name)


def _add_finger(spec, palm, k: int, stall_nm: float, breakaway_nm: float) -> None:
    r, j = bh.FINGER_R[k - 1], bh.FINGER_J[k - 1]
    # Row 1 of the D-H table: Tx(r Aw) Rz(r theta_spread - j pi/2) Tz(Dw).
    base_pos, base_quat = [r * bh.AW_M, 0.0, bh.DW_M], _quat_z(-j * np.pi / 2)
    if r != 0:  # F1, F2: a knuckle that turns about the spread axis
        parent = palm.add_body(name=f"bh_f{k}_knuckle", pos=base_pos, quat=base_quat)
        parent.add_joint(name=f"bh_j{k}1", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, r],
                         range=bh.SPREAD_RANGE_RAD, limited=True, damping=0.05, armature=1e-4)
        _add_link_box(parent, bh.link_geom(k, "knuckle"), [0.6 * bh.A1_M, 0, -0.012], [0.4 * bh.A1_M, 0.011, 0.009],
                      bh.KNUCKLE_MASS_KG)
        prox_pos, prox_quat = [bh.A1_M, 0, 0], _quat_x(np.pi / 2)
    else:  # F3 is fixed to the palm: compose the knuckle frame into its pose
        parent = palm
        palm.add_geom(name=bh.link_geom(k, "knuckle"), type=mujoco.mjtGeom.mjGEOM_BOX,
                      pos=[0, 0.6 * bh.A1_M, bh.DW_M - 0.012], size=[0.011, 0.4 * bh.A1_M, 0.009],
                      rgba=HAND_RGBA, mass=bh.KNUCKLE_MASS_KG, **HAND_COLLISION)
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, base_quat)
        prox_pos = np.asarray(base_pos) + rot.reshape(3, 3) @ [bh.A1_M, 0, 0]
        prox_quat = np.zeros(4)
        mujoco.mju_mulQuat(prox_quat, base_quat, _quat_x(np.pi / 2))
    # Row 2: Rx(pi/2) Tx(A1) Rz(theta_proximal).
    prox = parent.add_body(name=f"bh_f{k}_proximal", pos=prox_pos, quat=prox_quat)
    prox.add_joint(name=f"bh_j{k}2", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, 1],
                   range=bh.PROXIMAL_RANGE_RAD, limited=True, damping=0.02, armature=2e-5)
    _add_link_box(prox, bh.link_geom(k, "proximal"), [bh.A2_M / 2, 0, 0],
                  [bh.A2_M / 2, bh.PROXIMAL_HALF_THICK_M, bh.FINGER_HALF_WIDTH_M], bh.PROXIMAL_MASS_KG)
    # Row 3: Tx(A2) Rz(theta_distal + Phi3).
    dist = prox.add_body(name=f"bh_f{k}_distal", pos=[bh.A2_M, 0, 0], quat=_quat_z(bh.PHI3_RAD))
    dist.add_joint(name=f"bh_j{k}3", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, 1],
                   range=bh.DISTAL_RANGE_RAD, limited=True, damping=0.01, armature=1e-5)
    # The palmar face of the distal link lies at y = D3, so the tip site sits on it.
    half_len = bh.A3_M / 2
    _add_link_box(dist, bh.link_geom(k, "distal"), [half_len, bh.D3_M - bh.DISTAL_HALF_THICK_M, 0],
                  [half_len, bh.DISTAL_HALF_THICK_M, bh.FINGER_HALF_WIDTH_M], bh.DISTAL_MASS_KG)
    # Row T: Rx(-pi/2) Tx(A3) Tz(D3) puts the tip at (A3, D3, 0).
    dist.add_site(name=f"bh_f{k}_tip", pos=[bh.A3_M, bh.D3_M, 0], size=[0.003], rgba=(1, 0, 0, 1))
    dist.add_site(name=f"bh_f{k}_strain_site", pos=[0, 0, 0], size=[0.002])
    spec.add_sensor(name=f"bh_f{k}_strain", type=mujoco.mjtSensor.mjSENS_TORQUE,
                    objtype=mujoco.mjtObj.mjOBJ_SITE, objname=f"bh_f{k}_strain_site")
    _add_tactile_grid(spec, dist, f"f{k}_tip", [half_len, bh.D3_M, 0], [0, 0, 1], [1, 0, 0],
                      2 * bh.FINGER_HALF_WIDTH_M, bh.A3_M, [0, 1, 0])
    _add_finger_drive(spec, palm, k, base_pos, stall_nm, breakaway_nm)


def _add_finger_drive(spec, palm, k: int, base_pos, stall_nm: float, breakaway_nm: float) -> None:
    """Finger k's motor, its gear to the distal joint and the TorqueSwitch to the proximal one."""
    # The finger motor: a rotor in proximal-equivalent radians.
    rotor = palm.add_body(name=f"bh_f{k}_rotor", pos=base_pos)
    add_inertia_only(rotor, mass_kg=1e-3, radius_m=0.004)
    rotor.add_joint(name=f"bh_f{k}_motor", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, 1],
                    range=bh.PROXIMAL_RANGE_RAD, limited=True, armature=bh.MOTOR_ARMATURE, damping=0.05)
    act = spec.add_actuator(name=f"bh_f{k}", target=f"bh_f{k}_motor", trntype=mujoco.mjtTrn.mjTRN_JOINT)
    act.set_to_position(kp=bh.MOTOR_KP_NM_PER_RAD)
    act.ctrlrange, act.ctrllimited = bh.PROXIMAL_RANGE_RAD, True
    act.forcerange, act.forcelimited = (-stall_nm, stall_nm), True
    # Distal gear: distal = motor / 3 (375:1 against 125:1).
    spec.add_equality(name=f"bh_f{k}_distal_gear", type=mujoco.mjtEq.mjEQ_JOINT, name1=f"bh_j{k}3",
                      name2=f"bh_f{k}_motor", data=_poly(0.0, bh.DISTAL_RATIO))
    # TorqueSwitch: a slip clutch between the motor and the proximal link.
    clutch = spec.add_tendon(name=f"bh_f{k}_torqueswitch", frictionloss=breakaway_nm)
    clutch.wrap_joint(f"bh_f{k}_motor", 1.0)
    clutch.wrap_joint(f"bh_j{k}2", -1.0)
    # Stiff friction so that a held clutch creeps by well under a degree a second.
    clutch.solref_friction = [0.004, 1.0]
    clutch.solimp_friction = [0.99, 0.999, 0.001, 0.5, 2.0]


def build(spec: mujoco.MjSpec, wrist, scene) -> None:
    """Adds the hand under the wrist, palm facing down, with the scene's levers (mogx.models.scene.SceneConfig):
    each finger motor's stall torque and its TorqueSwitch's breakaway torque (finger_stall_nm, breakaway_nm,
    proximal-equivalent); the links' contact (mogx.models.hand.set_hand_contact)."""
    palm = wrist.add_body(name=bh.PALM_BODY, quat=_quat_x(np.pi), gravcomp=1.0)
    hx, hy, hz = bh.PALM_HALF_SIZE_M
    palm_top_m = bh.PALM_FACE_BELOW_WRIST_M
    palm.add_geom(name=bh.PALM_GEOM, type=mujoco.mjtGeom.mjGEOM_BOX, pos=[0, 0, palm_top_m - hz],
                  size=[hx, hy, hz], rgba=HAND_RGBA, mass=bh.PALM_MASS_KG, **HAND_COLLISION)
    _add_tactile_grid(spec, palm, "palm", [0, 0, palm_top_m], [1, 0, 0], [0, 1, 0], 2 * hx * 0.9, 2 * hy * 0.8,
                      [0, 0, 1])
    palm.add_site(name="bh_palm_center", pos=[0, 0, palm_top_m], size=[0.003])
    for k in bh.FINGERS:
        _add_finger(spec, palm, k, scene.finger_stall_nm, scene.breakaway_nm)

    spec.add_equality(name="bh_spread_coupling", type=mujoco.mjtEq.mjEQ_JOINT, name1="bh_j21", name2="bh_j11",
                      data=_poly(0.0, 1.0))
    act = spec.add_actuator(name=bh.SPREAD_ACTUATOR, target="bh_j11", trntype=mujoco.mjtTrn.mjTRN_JOINT)
    act.set_to_position(kp=5.0)
    act.ctrlrange, act.ctrllimited = bh.SPREAD_RANGE_RAD, True
    act.forcerange, act.forcelimited = (-bh.SPREAD_STALL_NM, bh.SPREAD_STALL_NM), True
    for name in bh.HAND_JOINTS:
        spec.add_sensor(name=f"{name}_pos", type=mujoco.mjtSensor.mjSENS_JOINTPOS,
                        objtype=mujoco.mjtObj.mjOBJ_JOINT, objname=name)


# a fingertip is the last 15 mm of the distal link: the pad of the fingertip's tactile array
TIP_LENGTH_M = 0.015


def _finger(k: int) -> Finger:
    # link frames: x along the link, y palmar, z across; the distal link's palmar face is at y = D3
    proximal = Link("proximal", (bh.link_geom(k, "proximal"),))
    distal = Link("distal", (bh.link_geom(k, "distal"),), back_below_m=bh.D3_M - bh.DISTAL_HALF_THICK_M,
                  tip_from_m=bh.A3_M - TIP_LENGTH_M)
    return Finger(name=f"f{k}", links=(proximal, distal), tip_site=bh.TIP_SITES[k - 1],
                  actuators=((bh.FINGER_ACTUATORS[k - 1], 1.0),),
                  pose=((bh.MOTOR_JOINTS[k - 1], 1.0), (bh.PROXIMAL_JOINTS[k - 1], 1.0),
                        (bh.DISTAL_JOINTS[k - 1], bh.DISTAL_RATIO)),
                  flex_joints=(bh.PROXIMAL_JOINTS[k - 1], bh.DISTAL_JOINTS[k - 1]),
                  other_geoms=(bh.link_geom(k, "knuckle"),), rest_rad=bh.PHI3_RAD)


def closing_directions_rad(spread_rad: float) -> np.ndarray:
    """Each finger's closing direction in the palm plane (F3 fixed; F1, F2 turned by the spread)."""
    return np.array([np.pi / 2 - spread_rad, np.pi / 2 + spread_rad, -np.pi / 2])


BARRETT = Hand(
    name="barrett", title="BarrettHand BH8-282",
    source="built from the published D-H table, ranges, gearing and loads (mogx/models/hands/barrett/barrett_constants.py)",
    licence="mogx's own model (MIT, as mogx)",
    build=build, fingers=tuple(_finger(k) for k in bh.FINGERS),
    opposition=Opposition(
        meaning="spread: F1 and F2 turn about the palm normal, opposite ways, from side by side (0) "
                "to opposing each other (pi); F3 is fixed",
        range_rad=bh.SPREAD_RANGE_RAD, actuators=((bh.SPREAD_ACTUATOR, 1.0, 0.0),),
        pose=tuple((joint, 1.0, 0.0) for joint in bh.SPREAD_JOINTS), fingers=("f1", "f2")),
    palm_body=bh.PALM_BODY, palm_geoms=(bh.PALM_GEOM,), palm_face_m=bh.PALM_FACE_BELOW_WRIST_M,
    joints=bh.HAND_JOINTS, flex_range_rad=bh.PROXIMAL_RANGE_RAD, wrist_prefix="bh_",
    tactile_prefix=bh.TACTILE_PREFIX,
    tactile_pads=tuple((pad, bh.TACTILE_GRID[0] * bh.TACTILE_GRID[1]) for pad in ("palm", "f1_tip", "f2_tip", "f3_tip")),
    strain_sensors=bh.STRAIN_SENSORS,
    # below the tip sites and the distal joint axes the links reach a half thickness further (the
    # proximal's, the thicker), and 2 mm to spare
    reach_sites=bh.TIP_SITES, reach_joints=bh.DISTAL_JOINTS, reach_margin_m=bh.PROXIMAL_HALF_THICK_M + 0.002,
    lift_offset_m=bh.DW_M, scene_settings=("finger_stall_nm", "breakaway_nm"),
    closing_directions_rad=closing_directions_rad,
)
