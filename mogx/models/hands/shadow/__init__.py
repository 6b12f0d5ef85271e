"""The Shadow Dexterous Hand (E series), five fingers with an opposable thumb: the model that
gymnasium-robotics 1.4.2 ships (its 92-touch-sensor variant), loaded from its files unmodified
(assets/, with their licences and SOURCE.md) and mounted palm down on the wrist carriage.

Its joints follow the package's names (OpenAI's numbering: J0 is a finger's distal joint, J3 its
abduction; THJ4 the thumb's base rotation, THJ3 its abduction towards the palm). The routine drives
each finger as its own tendons do: a finger's flexion f sets its knuckle (J2) and middle joint (J1)
targets to f, and its distal joint (J0) follows J1 through the model's coupling tendon. The thumb's
flexion closes it towards the palm (THJ3, at 1.222 / 1.571 of f, so both end together) and curls
its tip (THJ0 = -f). The opposition, drawn per grasp as the Barrett's spread is, is the thumb's
base rotation THJ4: from beside the index finger (0) to under the fingers (2.094 rad). The finger
abductions, the little finger's metacarpal and THJ1, THJ2 are held at 0 by their servos.

The package's own wrist (WRJ1, WRJ0) and forearm are left out: the carriage is the arm. The
collision geoms (its capsules and palm boxes) collide as mogx's hand geoms do; the package's finger-
thumb contact pairs stay.
"""

from pathlib import Path

import mujoco
import numpy as np

from mogx.models.hand import HAND_COLLISION, Finger, Hand, Link, Opposition, load_package_model, mount_package_hand
from mogx.models.scene import bin_settings
from mogx.models.wrist import FIRM_PUSH_N

ASSETS = Path(__file__).parent / "assets"
PACKAGE_PREFIX = "robot0:"  # the package's prefix of every name
MOUNT_PREFIX = "sh_"  # mogx's, added when the package's hand is attached
P = MOUNT_PREFIX + PACKAGE_PREFIX
SHADOW_PALM = "sh_palm"  # mogx's palm frame (Hand.palm_body), which holds the package's palm
FINGERS = ("ff", "mf", "rf", "lf")  # fore, middle, ring, little; then the thumb "th"
# The package's link lengths (robot.xml body offsets, m): proximal, middle, distal (knuckle to tip site)
FINGER_LINKS_M = (0.045, 0.025, 0.026)
THUMB_LINKS_M = (0.038, 0.032, 0.0275)
FLEX_RANGE_RAD = (0.0, 1.571)  # a finger's J2 and J1 (robot.xml)
THJ3_RANGE_RAD = (0.0, 1.222)
THJ4_RANGE_RAD = (-1.047, 1.047)
THUMB_ABDUCTION_GAIN = THJ3_RANGE_RAD[1] / FLEX_RANGE_RAD[1]
# The mount: the palm's box (C_palm0, half thickness 11.1 mm along the package palm's y) is turned so its
# palmar side (-y) faces down and the fingers (+z) run along the wrist frame's x; the carriage's axis
# stands over the proximal phalanges, 35 mm beyond the knuckles (package palm frame (0.011, 0, 0.13); the
# knuckles are at z = 0.095), the middle of what the curling fingers and the thumb close on, as the
# Barrett's axis stands over the middle of its three fingers; the palm's mid-plane 30 mm below the wrist.
# Over the palm (z = 0.07) the fingers closed in front of the pile's centre: small hemispheres 1 of 96
# grasps against 17, small spheres 14 against 41 (benchmarks/results/success_by_kind_shadow.json against
# success_by_kind_shadow_heaps.json, kinds without settings of their own; docs/journal.md, "Settings per
# kind and size for the other hands").
PALM_POINT_UNDER_WRIST_M = (0.011, 0.0, 0.13)
PALM_MID_BELOW_WRIST_M = 0.03
PALM_HALF_THICK_M = 0.0111
# the last 10 mm of a distal phalanx (26 mm from its joint to the tip, the thumb's 27.5) is its fingertip
FINGERTIP_FROM_M = {"finger": FINGER_LINKS_M[2] - 0.010, "th": THUMB_LINKS_M[2] - 0.010}
# The package's capsules: a finger's proximal is 10 mm thick, the thumb's 13 mm; 2 mm to spare
REACH_MARGIN_M = 0.013 + 0.002
# 92 touch sensors (shared_touch_sensors_92.xml), in its order: palm 8; ff, mf, rf 17 each (proximal 7,
# middle 5, tip 5); lf 18 (its metacarpal 1 besides); thumb 15 (proximal, middle, tip 5 each)
TACTILE_PADS = (("palm", 8), ("ff", 17), ("mf", 17), ("rf", 17), ("lf", 18), ("th", 15))
# R maps the package palm frame into the mounted palm frame (z: the palm's normal, out of its face)
_R = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
_LINK_FRAME = dict(along=(0.0, 0.0, 1.0), palmar=(0.0, -1.0, 0.0))  # capsules along z; palmar side -y
# The thumb's pad is on its links' -x side, not -y: its middle and distal joints (THJ1, THJ0) turn about y
# and THJ0 (-1.571..0) curls the tip towards -x, and the package's own thumb-tip touch site (Tch_thtip,
# robot.xml) is a plate at x = -5 mm where the fingers' (class D_Touch) are at y = -4 mm. Its proximal
# closes on the palm by THJ3, about x, towards -y: that link's grasping face stays -y.
THUMB_PAD_FRAME = dict(along=(0.0, 0.0, 1.0), palmar=(-1.0, 0.0, 0.0))


def _package_hand() -> mujoco.MjSpec:
    """The package's model with its wrist joint, and what refers to it, removed."""
    child = load_package_model(ASSETS / "hand.xml")
    Q = PACKAGE_PREFIX
    wrist = [e for e in (*child.actuators, *child.sensors, *child.tendons) if "WRJ" in e.name]
    for element in wrist + [child.joint(Q + "WRJ0")]:  # WRJ1 is the wrist body's, which is not attached
        child.delete(element)
    for mesh in [m for m in child.meshes if m.name.startswith(Q + "forearm")]:  # the forearm is not attached
        child.delete(mesh)
    for geom in child.geoms:
        if geom.name.startswith(Q + "C_"):  # the collision geoms (class DC_Hand)
            for key, value in HAND_COLLISION.items():
                setattr(geom, key, value)
        elif geom.contype or geom.conaffinity:  # two 1 mm boxes of the thumb's visual set
            geom.contype = geom.conaffinity = 0
    return child


def build(spec: mujoco.MjSpec, wrist, scene) -> None:
    """Adds the hand under the wrist, palm facing down."""
    child = _package_hand()
    # the scene's sizes, not the package's (its 100 contacts would not hold a bin of objects)
    for name in ("njmax", "nconmax", "nuser_jnt", "nuser_site", "nuser_tendon", "nuser_actuator", "nuser_sensor"):
        setattr(child, name, -1)
    pos = np.array([0.0, 0.0, PALM_MID_BELOW_WRIST_M]) - _R @ np.asarray(PALM_POINT_UNDER_WRIST_M)
    mount_package_hand(spec, wrist, SHADOW_PALM, child.body(PACKAGE_PREFIX + "palm"), MOUNT_PREFIX, _R, pos)


def _finger(name: str) -> Finger:
    j = f"{P}{name.upper()}J"
    links = tuple(Link(link, (f"{P}C_{name}{link}",), **_LINK_FRAME,
                       tip_from_m=FINGERTIP_FROM_M["finger"] if link == "distal" else None)
                  for link in ("proximal", "middle", "distal"))
    return Finger(name=name, links=links, tip_site=f"{P}S_{name}tip",
                  actuators=((f"{P}A_{name.upper()}J2", 1.0), (f"{P}A_{name.upper()}J1", 1.0)),
                  pose=((j + "2", 1.0), (j + "1", 1.0), (j + "0", 1.0)), flex_joints=(j + "2", j + "1", j + "0"))


def _thumb() -> Finger:
    links = tuple(Link(link, (f"{P}C_th{link}",), **(_LINK_FRAME if link == "proximal" else THUMB_PAD_FRAME),
                       tip_from_m=FINGERTIP_FROM_M["th"] if link == "distal" else None)
                  for link in ("proximal", "middle", "distal"))
    return Finger(name="th", links=links, tip_site=P + "S_thtip",
                  actuators=((P + "A_THJ3", THUMB_ABDUCTION_GAIN), (P + "A_THJ0", -1.0)),
                  pose=((P + "THJ3", THUMB_ABDUCTION_GAIN), (P + "THJ0", -1.0)), flex_joints=(P + "THJ3", P + "THJ0"))


# Settings per kind and size: each the best of four rows on grasp ids 0-31 (the hand's own, the narrow heap,
# the heap, the heap with the thumb opposed and a shallower aim), taken where it picks at least 2 more of the
# 32 than the hand's own (`benchmarks/sweep.py --hand shadow --hand-only`, benchmarks/results/sweep_shadow_kinds.json;
# docs/journal.md, "Settings per kind and size for the other hands"). 50 large objects lie one or two layers
# deep in the bins sized for the BarrettHand; a heap (mogx.models.scene.HEAP_BOWL) lifts most large kinds.
HEAP, NARROW_HEAP = bin_settings("heap"), bin_settings("narrow_heap")
# the thumb's base rotated under the fingers (THJ4 0.45-1.047 rad), the palm aimed 0-4 cm below the top
OPPOSED_THUMB = {"spread_range_rad": (1.5, THJ4_RANGE_RAD[1] - THJ4_RANGE_RAD[0]), "depth_range_m": (0.0, 0.04)}
# The small pointed kinds (0-2 of 32 on every row above, and with a flatter or open preshape, along the bin's
# diagonal or in a wide hopper): in the small sizes' bin the palm rests on the 9 cm walls over one layer, 1-6
# of the 50 inside its claw. In the tray (mogx.models.scene.TRAY) it spans the pile, with the arm's firmer push
# (mogx.models.wrist.FIRM_PUSH_N): cones 10 of 32, square pyramids 14, triangular pyramids 9 (against none with
# the push alone); the small triangular prisms take the push alone, 6 against 2 (the tray throws 37 of them out
# over 32 grasps) (benchmarks/results/sweep_shadow_small_pointed_funnel.json, sweep_shadow_small_pointed_push.json)
FIRM_PUSH = {"wrist_push_n": FIRM_PUSH_N}
TRAY_PUSH = {**bin_settings("tray"), **FIRM_PUSH}
KIND_SETTINGS = {
    ("sphere", "large"): {**HEAP, **OPPOSED_THUMB},  # 5 -> 10 of 32
    ("hemisphere", "large"): HEAP,  # 8 -> 11
    ("cone", "large"): HEAP,  # 1 -> 12
    ("square_pyramid", "large"): HEAP,  # 2 -> 12
    ("triangular_pyramid", "large"): HEAP,  # 0 -> 8
    ("cylinder", "large"): NARROW_HEAP,  # 10 -> 15
    ("hexagonal_prism", "large"): NARROW_HEAP,  # 6 -> 14
    ("triangular_prism", "large"): HEAP,  # 8 -> 13
    ("cone", "small"): TRAY_PUSH,  # 0 -> 10
    ("square_pyramid", "small"): TRAY_PUSH,  # 2 -> 14
    ("triangular_pyramid", "small"): TRAY_PUSH,  # 0 -> 9
    ("triangular_prism", "small"): FIRM_PUSH,  # 2 -> 6
    ("torus", "small"): HEAP,  # 3 -> 7
}

JOINTS = tuple(f"{P}{f.upper()}J{i}" for f in FINGERS[:3] for i in (3, 2, 1, 0)) + tuple(
    f"{P}LFJ{i}" for i in (4, 3, 2, 1, 0)) + tuple(f"{P}THJ{i}" for i in (4, 3, 2, 1, 0))

SHADOW = Hand(
    name="shadow", title="Shadow Dexterous Hand",
    source="gymnasium-robotics 1.4.2 (PyPI), gymnasium_robotics/envs/assets/hand: its files, unmodified, in "
           "mogx/models/hands/shadow/assets (SOURCE.md)",
    licence="Apache-2.0 (the ShadowHand model notice, assets/LICENSE.md); the package itself MIT",
    build=build, fingers=tuple(_finger(f) for f in FINGERS) + (_thumb(),),
    opposition=Opposition(
        meaning="the thumb's base rotation THJ4 = value - 1.047: beside the index finger (0) to under the "
                "fingers (2.094)",
        range_rad=(0.0, THJ4_RANGE_RAD[1] - THJ4_RANGE_RAD[0]),
        actuators=((P + "A_THJ4", 1.0, THJ4_RANGE_RAD[0]),), pose=((P + "THJ4", 1.0, THJ4_RANGE_RAD[0]),),
        fingers=("th",)),
    palm_body=SHADOW_PALM, palm_geoms=(P + "C_palm0", P + "C_palm1", P + "C_lfmetacarpal"),
    palm_face_m=PALM_MID_BELOW_WRIST_M + PALM_HALF_THICK_M,
    joints=JOINTS, flex_range_rad=FLEX_RANGE_RAD, wrist_prefix="sh_", tactile_prefix=P + "TS_",
    tactile_pads=TACTILE_PADS, strain_sensors=(),
    reach_sites=tuple(f"{P}S_{f}tip" for f in FINGERS + ("th",)),
    reach_joints=tuple(f"{P}{f.upper()}J0" for f in FINGERS + ("th",)), reach_margin_m=REACH_MARGIN_M,
    lift_offset_m=PALM_MID_BELOW_WRIST_M + PALM_HALF_THICK_M,
    # the opposition's whole range; fingers half open at the start (0.5 rad at each of J2, J1, J0: the
    # Barrett's 0.9 curls them into a hook that stands on the pile, 3 of 32 large spheres; 0.3: 4, 0.5: 6)
    settings={"spread_range_rad": (0.0, THJ4_RANGE_RAD[1] - THJ4_RANGE_RAD[0]), "preshape_rad": 0.5},
    kind_settings=KIND_SETTINGS,
)
