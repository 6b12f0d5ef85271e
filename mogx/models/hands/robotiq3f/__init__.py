"""The Robotiq 3-Finger Adaptive Robot Gripper (the "S model"), three underactuated fingers, two of
which turn about the palm's normal (its scissor): the geometry and masses that robosuite 1.5.2 ships
(robotiq_gripper_s.xml and its meshes, from ROS-Industrial's s-model_articulated; assets/, unmodified,
MIT, with SOURCE.md), mounted palm down on the wrist carriage, with mogx's own drive.

robosuite's file drives joint 1 of each finger and couples joints 2 and 3 to it by equalities that
contradict their limits (joint 2 = -joint 1), so its fingers jam; mogx replaces its actuators, tendons
and coupling equalities (the scissor's equality stays) with the gripper's underactuation as the
Robotiq's linkage works: one motor a finger pulls the three joints together (a fixed tendon, joint 1
+ joint 2 + joint 3, under a force-bounded position servo), and springs hold joints 2 and 3 open, so
a free finger closes from its base and a finger whose proximal phalanx is stopped curls its others
round the object. Fingers B and C (robosuite's finger_1, finger_2) stand on one side, A (finger_middle)
opposite; the opposition is the scissor joint: B and C towards each other (0.11 rad), parallel (0.29,
robosuite's rest) or spread (0.48), ROS-Industrial's corrected range of the scissor about the parallel
pose (-0.1784, +0.192 rad).
"""

from pathlib import Path

import mujoco
import numpy as np

from mogx.models.hand import HAND_COLLISION, Finger, Hand, Link, Opposition, load_package_model, mount_package_hand
from mogx.models.scene import bin_settings
from mogx.models.wrist import FIRM_PUSH_N

ASSETS = Path(__file__).parent / "assets"
PREFIX = "rq_"  # mogx's, added when robosuite's gripper is attached
ROBOTIQ_PALM = "rq_palm_frame"  # mogx's palm frame (Hand.palm_body), which holds robosuite's palm
FINGERS = {"b": "finger_1", "c": "finger_2", "a": "finger_middle"}  # the Robotiq's names -> robosuite's
GEOM_OF = {"b": "f1", "c": "f2", "a": "f3"}  # robosuite's geom prefix of each finger
SCISSOR_PARALLEL_RAD = 0.29  # robosuite's reference pose: B and C parallel, facing A
SCISSOR_RANGE_RAD = (SCISSOR_PARALLEL_RAD - 0.1784, SCISSOR_PARALLEL_RAD + 0.192)  # ROS-Industrial's limits
# ROS-Industrial's corrected limits of a finger's joints (s-model_articulated: joint_1 0.0495-1.2218,
# joint_2 0-1.5708, joint_3 0.0523-1.2217 in magnitude), from 0 here: robosuite's links start straight
JOINT_RANGES_RAD = ((0.0, 1.2218), (0.0, 1.5708), (0.0, 1.2217))
DRIVE_RANGE_RAD = (0.0, sum(hi for _, hi in JOINT_RANGES_RAD))  # the tendon: the three joints' sum
# the routine's flexion, over the walk's reach (the Barrett's proximal range, 140 deg, which its walk
# crosses in about 80 ticks), drives the tendon across its range
FLEX_RANGE_RAD = (0.0, np.deg2rad(140.0))
FLEX_GAIN = DRIVE_RANGE_RAD[1] / FLEX_RANGE_RAD[1]
# The drive. Robotiq's published grip force at the fingertips is 30-70 N (about 15-60 N a finger at
# 0.12 m from joint 1, 2-7 N m); 4 N m, within it. Joints 2 and 3 are held open by springs of 1 N m/rad,
# so a free finger's joint 2 bends by less than 0.1 rad under the servo's running torque (measured).
FINGER_STALL_NM = 4.0
FINGER_KP_NM_PER_RAD = 10.0
PHALANX_SPRING_NM_PER_RAD = 1.0
SCISSOR_KP, SCISSOR_STALL_NM = 20.0, 2.0  # robosuite's kp
# robosuite's phalanges weigh 23-86 g with inertias of 20-650 g cm^2 (2e-6 to 6.5e-5 kg m^2) and no armature: stiff contacts then
# fling objects metres high (measured); the reflected inertia of the motor's gearing, as the Shadow
# hand's joints carry (1e-3 kg m^2), makes the contacts stable
PHALANX_ARMATURE = 1e-3
# Mount: robosuite's palm frame has the fingers along +y and A on +x; mogx's palm frame has them along z
# (the palm's normal) with A on +y, as the Barrett's F3. The palm's mesh spans y -0.054..0.051 m.
_R = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
PALM_BACK_M, PALM_FACE_M = 0.054, 0.0508
# Link frames (each link body's, from robosuite's geometry): joints turn about z, so x runs along a link and
# y is its palmar side. Joint 1's link runs to joint 2 at (0.05, -0.028); the distal's pad is a plate turned
# 30 deg about z at (0.017, 0.019); its last 10 mm along the link is the fingertip.
_PROXIMAL_ALONG = np.array([0.05, -0.028, 0.0]) / np.hypot(0.05, 0.028)
_TURN_30 = np.deg2rad(30.0)
LINK_FRAMES = {
    "proximal": dict(along=tuple(_PROXIMAL_ALONG), palmar=(-_PROXIMAL_ALONG[1], _PROXIMAL_ALONG[0], 0.0)),
    "middle": dict(along=(1.0, 0.0, 0.0), palmar=(0.0, 1.0, 0.0), back_below_m=-0.010),
    "distal": dict(along=(np.cos(_TURN_30), np.sin(_TURN_30), 0.0), palmar=(-np.sin(_TURN_30), np.cos(_TURN_30), 0.0),
                   tip_from_m=0.020),
}
REACH_MARGIN_M = 0.016 + 0.002  # the links' mesh half width (15.4 mm), and 2 mm to spare


def _robosuite_gripper() -> mujoco.MjSpec:
    """robosuite's gripper without its drive (actuators, tendons, their equalities) and its sensor."""
    child = load_package_model(ASSETS / "robotiq_gripper_s.xml")
    child.compiler.degree = False  # robosuite reads its grippers in radians (its base.xml's compiler)
    for element in [*child.actuators, *child.sensors,
                    *(e for e in child.equalities if e.type == mujoco.mjtEq.mjEQ_TENDON), *child.tendons]:
        child.delete(element)
    for geom in child.geoms:
        if geom.contype or geom.conaffinity:  # its collision meshes and fingertip plates
            for key, value in HAND_COLLISION.items():
                setattr(geom, key, value)
    return child


def _add_drive(spec: mujoco.MjSpec, finger: str) -> None:
    name = PREFIX + FINGERS[finger]
    for i, (lo, hi) in enumerate(JOINT_RANGES_RAD, start=1):
        joint = spec.joint(f"{name}_joint_{i}")
        joint.range = [lo, hi]
        joint.armature = PHALANX_ARMATURE
        if i > 1:
            joint.stiffness = [PHALANX_SPRING_NM_PER_RAD, 0.0, 0.0]
    tendon = spec.add_tendon(name=f"{name}_drive")
    for i in (1, 2, 3):
        tendon.wrap_joint(f"{name}_joint_{i}", 1.0)
    act = spec.add_actuator(name=f"{name}_motor", target=f"{name}_drive", trntype=mujoco.mjtTrn.mjTRN_TENDON)
    act.set_to_position(kp=FINGER_KP_NM_PER_RAD)
    act.ctrlrange, act.ctrllimited = DRIVE_RANGE_RAD, True
    act.forcerange, act.forcelimited = (-FINGER_STALL_NM, FINGER_STALL_NM), True
    # the tip: the distal plate's centre; a touch cell over it
    link_3 = spec.body(f"{name}_link_3")
    pad = spec.geom(f"{PREFIX}{'finger_middle' if finger == 'a' else GEOM_OF[finger]}_pad_collision")
    link_3.add_site(name=f"{PREFIX}{finger}_tip", pos=pad.pos, size=[0.003])
    link_3.add_site(name=f"{PREFIX}touch_{finger}_tip", type=mujoco.mjtGeom.mjGEOM_BOX, pos=pad.pos, quat=pad.quat,
                    size=[pad.size[0] + 0.001, pad.size[1] + 0.004, pad.size[2] + 0.001], group=4)
    spec.add_sensor(name=f"{PREFIX}touch_{finger}_tip", type=mujoco.mjtSensor.mjSENS_TOUCH,
                    objtype=mujoco.mjtObj.mjOBJ_SITE, objname=f"{PREFIX}touch_{finger}_tip")


def build(spec: mujoco.MjSpec, wrist, scene) -> None:
    """Adds the gripper under the wrist, palm facing down."""
    gripper = mount_package_hand(spec, wrist, ROBOTIQ_PALM, _robosuite_gripper().body("palm"), PREFIX, _R,
                                 [0.0, 0.0, PALM_BACK_M])
    gripper.pos, gripper.quat = [0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]  # robosuite places it in its world
    spec.body(PREFIX + "palm").add_site(name=PREFIX + "touch_palm", type=mujoco.mjtGeom.mjGEOM_BOX,
                                        pos=[0.0, PALM_FACE_M, 0.0], size=[0.04, 0.004, 0.04], group=4)
    spec.add_sensor(name=PREFIX + "touch_palm", type=mujoco.mjtSensor.mjSENS_TOUCH,
                    objtype=mujoco.mjtObj.mjOBJ_SITE, objname=PREFIX + "touch_palm")
    for finger in FINGERS:
        _add_drive(spec, finger)
    scissor = spec.joint(PREFIX + "palm_finger_1_joint")
    scissor.range = list(SCISSOR_RANGE_RAD)
    spec.joint(PREFIX + "palm_finger_2_joint").range = [-SCISSOR_RANGE_RAD[1], -SCISSOR_RANGE_RAD[0]]
    act = spec.add_actuator(name=PREFIX + "scissor", target=PREFIX + "palm_finger_1_joint",
                            trntype=mujoco.mjtTrn.mjTRN_JOINT)
    act.set_to_position(kp=SCISSOR_KP)
    act.ctrlrange, act.ctrllimited = SCISSOR_RANGE_RAD, True
    act.forcerange, act.forcelimited = (-SCISSOR_STALL_NM, SCISSOR_STALL_NM), True


def _finger(finger: str) -> Finger:
    name, geom = PREFIX + FINGERS[finger], PREFIX + GEOM_OF[finger]
    plates = (f"{PREFIX}{'finger_middle' if finger == 'a' else GEOM_OF[finger]}_{p}_collision" for p in ("tip", "pad"))
    links = (Link("proximal", (f"{geom}_l1",), **LINK_FRAMES["proximal"]),
             Link("middle", (f"{geom}_l2",), **LINK_FRAMES["middle"]),
             Link("distal", (f"{geom}_l3", *plates), **LINK_FRAMES["distal"]))
    joints = tuple(f"{name}_joint_{i}" for i in (1, 2, 3))
    return Finger(name=finger, links=links, tip_site=f"{PREFIX}{finger}_tip", actuators=((f"{name}_motor", FLEX_GAIN),),
                  pose=((joints[0], FLEX_GAIN),), flex_joints=joints, other_geoms=(f"{geom}_l0",))


# Settings per kind and size: each the best of four rows on grasp ids 0-31 (the hand's own, the narrow heap,
# the heap, the heap with the fingers closer at the start), taken where it picks at least 2 more of the 32
# than the hand's own (`benchmarks/sweep.py --hand robotiq3f --hand-only`,
# benchmarks/results/sweep_robotiq3f_kinds.json; docs/journal.md, "Settings per kind and size for the other
# hands"). Open, its fingertips stand 0.21 m below the wrist, on the floor under a pile of 50 one or two layers
# deep, the palm 7 cm above it (benchmarks/trace_grasp.py); a heap (mogx.models.scene.HEAP_BOWL) meets them.
HEAP, NARROW_HEAP = bin_settings("heap"), bin_settings("narrow_heap")
CLOSER = {"preshape_rad": 0.35}  # joint 1 at 0.58 rad (FLEX_GAIN 1.64 a radian of flexion)
# B and C turned towards each other (its pinch side of the scissor), in the narrow heap: of 32, the small
# hemispheres and tori 3 each against 0, square and triangular pyramids 2 against 0, hexagonal prisms 4
# against 2 (benchmarks/results/sweep_robotiq3f_small_pinch.json, sweep_robotiq3f_small_pinch_more.json)
PINCH = {"spread_range_rad": (SCISSOR_RANGE_RAD[0], 0.2)}
# The small cones and triangular pyramids, which no row above lifts two of (0-2 of 32): the pinch in the steep
# funnel (mogx.models.scene.FUNNEL_BOWL, which slides them together under the hand) with the arm's firmer push
# (mogx.models.wrist.FIRM_PUSH_N): 9 and 7 of 32, against 4 and 1 in the narrow heap with the push, 1 and 2
# in the funnel without it (benchmarks/results/sweep_robotiq3f_small_pointed_funnel.json, sweep_robotiq3f_small_pointed_push.json)
FUNNEL_PINCH = {**bin_settings("funnel"), **PINCH, "wrist_push_n": FIRM_PUSH_N}
KIND_SETTINGS = {
    ("sphere", "small"): NARROW_HEAP,  # 0 -> 6 of 32
    ("sphere", "large"): {**HEAP, **CLOSER},  # 11 -> 23
    ("hemisphere", "small"): {**NARROW_HEAP, **PINCH},  # 0 -> 3
    ("hemisphere", "large"): NARROW_HEAP,  # 1 -> 15
    ("cuboid", "large"): HEAP,  # 0 -> 4
    ("cone", "large"): NARROW_HEAP,  # 0 -> 10
    ("square_pyramid", "small"): {**NARROW_HEAP, **PINCH},  # 0 -> 2
    ("square_pyramid", "large"): NARROW_HEAP,  # 2 -> 20
    ("cone", "small"): FUNNEL_PINCH,  # 0 -> 9
    ("triangular_pyramid", "small"): FUNNEL_PINCH,  # 0 -> 7
    ("triangular_pyramid", "large"): NARROW_HEAP,  # 0 -> 7
    ("cylinder", "small"): NARROW_HEAP,  # 2 -> 4
    ("cylinder", "large"): HEAP,  # 4 -> 8
    ("hexagonal_prism", "small"): {**NARROW_HEAP, **PINCH},  # 2 -> 4
    ("hexagonal_prism", "large"): HEAP,  # 6 -> 8
    ("triangular_prism", "small"): NARROW_HEAP,  # 2 -> 5
    ("triangular_prism", "large"): HEAP,  # 2 -> 16
    ("rectangular_prism", "small"): NARROW_HEAP,  # 2 -> 5
    ("torus", "small"): {**NARROW_HEAP, **PINCH},  # 0 -> 3
    ("torus", "large"): {**HEAP, **CLOSER},  # 1 -> 4
}

JOINTS = (PREFIX + "palm_finger_1_joint", PREFIX + "palm_finger_2_joint") + tuple(
    f"{PREFIX}{FINGERS[f]}_joint_{i}" for f in FINGERS for i in (1, 2, 3))

ROBOTIQ3F = Hand(
    name="robotiq3f", title="Robotiq 3-Finger Adaptive Robot Gripper",
    source="robosuite 1.5.2 (PyPI), robosuite/models/assets/grippers/robotiq_gripper_s.xml and its meshes "
           "(from ROS-Industrial's s-model_articulated), unmodified in mogx/models/hands/robotiq3f/assets "
           "(SOURCE.md); mogx's drive",
    licence="MIT (robosuite, assets/LICENSE)",
    build=build, fingers=tuple(_finger(f) for f in FINGERS),
    opposition=Opposition(
        meaning="the scissor: fingers B and C turn about the palm's normal, towards each other (0.11 rad), "
                "parallel facing A (0.29) or apart (0.48)",
        range_rad=SCISSOR_RANGE_RAD, actuators=((PREFIX + "scissor", 1.0, 0.0),),
        pose=((PREFIX + "palm_finger_1_joint", 1.0, 0.0), (PREFIX + "palm_finger_2_joint", -1.0, 0.0)),
        fingers=("b", "c")),
    palm_body=ROBOTIQ_PALM, palm_geoms=(PREFIX + "palm",), palm_face_m=PALM_BACK_M + PALM_FACE_M,
    joints=JOINTS, flex_range_rad=FLEX_RANGE_RAD, wrist_prefix=PREFIX, tactile_prefix=PREFIX + "touch_",
    tactile_pads=(("palm", 1), ("b_tip", 1), ("c_tip", 1), ("a_tip", 1)), strain_sensors=(),
    reach_sites=tuple(f"{PREFIX}{f}_tip" for f in FINGERS),
    reach_joints=tuple(f"{PREFIX}{FINGERS[f]}_joint_3" for f in FINGERS), reach_margin_m=REACH_MARGIN_M,
    lift_offset_m=PALM_BACK_M + PALM_FACE_M,
    # B and C from parallel to apart, the fingers a little open (joint 1 at 0.2 x 1.64 = 0.33 rad): over
    # large cuboids, cylinders, rectangular prisms and small spheres 0, 8.3, 22.9 and 2.1 % of 48 grasps
    # against 0, 0, 12.5 and 8.3 % with the whole scissor range at 0.3 (benchmarks/results/sweep_robotiq3f.json)
    settings={"spread_range_rad": (SCISSOR_PARALLEL_RAD, SCISSOR_RANGE_RAD[1]), "preshape_rad": 0.2},
    kind_settings=KIND_SETTINGS,
)
