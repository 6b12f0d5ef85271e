"""A robot hand as data: what every layer of mogx reads about a hand, and nothing it does.

A `Hand` names its model's source and licence, its fingers in order (each with its links from the
palm out, its tip and the actuators that flex it), the joint by which a finger opposes the others
(the BarrettHand's spread, the Shadow hand's thumb), its palm and its touch sensors. The scene
mounts it on the force-bounded wrist (mogx/models/wrist.py) with `build`; the policy flexes each
finger through `Finger.actuators` and draws the opposition per grasp; the evaluation names contact
parts from the links; the record's shapes come from `record_dims`; the analysis reads fingers,
opposition and palm from here. The hands: mogx/models/hands/.

Flexion is one number per finger, in radians of its first flexing joint: a free-closing finger
at flexion f has each of its `pose` joints at gain * f (the coupling the real hand has), and each
of its actuators gets the target gain * f.
"""

import dataclasses
from typing import Callable

import numpy as np

PARTS_PER_FINGER_EXTRA = ("tip", "side")  # after a finger's links, in its contact parts


@dataclasses.dataclass(frozen=True)
class Link:
    """A finger link that grasps with its palmar face: its collision geoms and its body frame's axes."""
    name: str  # "proximal", "middle", "distal"
    geoms: tuple[str, ...]
    along: tuple = (1.0, 0.0, 0.0)  # unit vector in the body frame, from the link's base towards the tip
    palmar: tuple = (0.0, 1.0, 0.0)  # unit vector in the body frame towards the grasping side
    back_below_m: float = 0.0  # a contact whose palmar coordinate is below this touches the link's back
    tip_from_m: float | None = None  # on the last link: a contact beyond this along the link is the fingertip


@dataclasses.dataclass(frozen=True)
class Finger:
    name: str  # "f1", "th"
    links: tuple[Link, ...]  # from the palm out
    tip_site: str
    actuators: tuple[tuple[str, float], ...]  # (actuator, gain): its target is gain x the flexion
    pose: tuple[tuple[str, float], ...]  # (joint, gain): a free-closing finger's joints at flexion f
    flex_joints: tuple[str, ...]  # its flexing joints from the palm out (as the analysis reads them)
    other_geoms: tuple[str, ...] = ()  # collision geoms that are no grasping surface (a knuckle)
    # the last link's angle from the palm's plane with every flex joint at 0 (the Barrett's distal rest, 42 deg)
    rest_rad: float = 0.0


@dataclasses.dataclass(frozen=True)
class Opposition:
    """The joint a grasp's opposition value (`spread_rad`, drawn per grasp) sets, and what it moves."""
    meaning: str
    range_rad: tuple[float, float]  # the values it may take
    actuators: tuple[tuple[str, float, float], ...]  # (actuator, gain, offset): target = offset + gain x value
    pose: tuple[tuple[str, float, float], ...]  # (joint, gain, offset)
    fingers: tuple[str, ...]  # the fingers it turns


@dataclasses.dataclass(frozen=True)
class Hand:
    name: str
    title: str
    source: str  # where the model and its numbers come from
    licence: str
    build: Callable  # build(spec, wrist_body, scene_config): adds the hand under the wrist, palm down
    fingers: tuple[Finger, ...]
    opposition: Opposition
    palm_body: str  # its frame: origin at the wrist, z from the wrist towards the fingers
    palm_geoms: tuple[str, ...]
    palm_face_m: float  # the palm's face, along the palm frame's z
    joints: tuple[str, ...]  # the joint angles stored per grasp, in this order
    flex_range_rad: tuple[float, float]  # of every finger's flexion
    wrist_prefix: str  # the wrist carriage's names begin with this
    tactile_prefix: str  # touch sensors whose names begin with this, in model order
    tactile_pads: tuple[tuple[str, int], ...]  # (pad, cells), in that order
    strain_sensors: tuple[str, ...]  # torque sensors (3 components each); may be none
    reach_sites: tuple[str, ...]  # the lowest points of an open hand: these sites and joint anchors,
    reach_joints: tuple[str, ...]  # plus reach_margin_m (a link's half thickness)
    reach_margin_m: float
    lift_offset_m: float  # the wrist above the palm's face when lifted clear
    fixed_pose: tuple[tuple[str, float], ...] = ()  # joints held at a value throughout (not flexed)
    settings: dict = dataclasses.field(default_factory=dict)  # the hand's own defaults (mogx.rollout.settings)
    # (kind, size) -> the hand's own settings for that kind and size, measured (the Barrett's are
    # mogx.models.kinds.KIND_TUNING)
    kind_settings: dict = dataclasses.field(default_factory=dict)
    scene_settings: tuple[str, ...] = ()  # SceneConfig levers only this hand reads
    # closing_directions_rad(opposition) -> (fingers,) each finger's closing direction in the palm plane,
    # where the hand has it in closed form (else mogx.models.hand_kinematics measures it on the model)
    closing_directions_rad: Callable | None = None
    extra: str | None = None  # the package extra its model needs, if any

    @property
    def finger_names(self) -> tuple[str, ...]:
        return tuple(f.name for f in self.fingers)

    @property
    def part_names(self) -> tuple[str, ...]:
        """The contact parts, in the record's order: palm; per finger its links, tip, side; other."""
        per_finger = [f"{f.name}_{p}" for f in self.fingers
                      for p in tuple(link.name for link in f.links) + PARTS_PER_FINGER_EXTRA]
        return ("palm", *per_finger, "other")

    @property
    def tactile_cells(self) -> int:
        return sum(n for _, n in self.tactile_pads)

    @property
    def record_dims(self) -> dict:
        """The sizes of the record's hand-shaped axes (mogx/rollout/record.py)."""
        return {"joints": len(self.joints), "fingers": len(self.fingers), "strain": len(self.strain_sensors),
                "cells": self.tactile_cells, "parts": len(self.part_names)}

    def describe(self) -> dict:
        """What a data set records of its hand (its `hand` attribute), as plain JSON."""
        return {"name": self.name, "title": self.title, "source": self.source, "licence": self.licence,
                "fingers": [{"name": f.name, "links": [link.name for link in f.links], "flex_joints": list(f.flex_joints)}
                            for f in self.fingers],
                "opposition": {"meaning": self.opposition.meaning, "range_rad": list(self.opposition.range_rad),
                               "fingers": list(self.opposition.fingers)},
                "joints": list(self.joints), "part_names": list(self.part_names),
                "tactile_pads": [list(p) for p in self.tactile_pads], "strain_sensors": list(self.strain_sensors)}

    def finger_parts(self, k: int) -> tuple[tuple[int, ...], int, int]:
        """Finger k's contact parts, as indices into part_names: (its links', its tip's, its side's)."""
        finger, names = self.fingers[k], self.part_names
        links = tuple(names.index(f"{finger.name}_{link.name}") for link in finger.links)
        return links, names.index(f"{finger.name}_tip"), names.index(f"{finger.name}_side")

    @property
    def pose_terms(self) -> tuple[tuple[str, float, float, float, int], ...]:
        """(joint, flexion gain, opposition gain, offset, finger or -1) of every joint a hand pose sets: a
        pose's joint = offset + flexion gain x its finger's flexion + opposition gain x the opposition."""
        rows = {joint: (0.0, 0.0, value, -1) for joint, value in self.fixed_pose}
        for k, finger in enumerate(self.fingers):
            rows.update({joint: (gain, 0.0, 0.0, k) for joint, gain in finger.pose})
        rows.update({joint: (0.0, gain, offset, -1) for joint, gain, offset in self.opposition.pose})
        return tuple((joint, *row) for joint, row in rows.items())

    def pose(self, flex_rad, opposition_rad) -> dict:
        """Joint name -> qpos of the hand with every finger free-closed to flex_rad, or each to its own
        ({finger name: flexion}, a finger left out at 0)."""
        flex = [flex_rad.get(f.name, 0.0) if isinstance(flex_rad, dict) else flex_rad for f in self.fingers]
        return {joint: offset + flex_gain * (flex[k] if k >= 0 else 0.0) + opp_gain * opposition_rad
                for joint, flex_gain, opp_gain, offset, k in self.pose_terms}

    def opposition_samples(self, n: int = 5) -> np.ndarray:
        lo, hi = self.opposition.range_rad
        return np.linspace(lo, hi, n)


# Collision groups (contype / conaffinity bits): a hand never collides with itself, objects collide
# with everything, the bin with hand and objects.
HAND_BIT, OBJECT_BIT, BIN_BIT = 2, 1, 4
HAND_COLLISION = dict(contype=HAND_BIT, conaffinity=BIN_BIT)


def set_hand_contact(spec, friction: float, solref_s: float, condim: int) -> None:
    """Sliding friction, contact time constant and contact dimensionality of every collision geom of
    the hand (the rolling and torsional coefficients stay MuJoCo's)."""
    for geom in spec.geoms:
        if geom.contype == HAND_BIT:
            geom.friction = [friction, geom.friction[1], geom.friction[2]]
            geom.solref = [solref_s, 1.0]
            geom.condim = condim


def load_package_model(path) -> "mujoco.MjSpec":
    """A package's hand model file as a spec, its meshes found by absolute path (so that a data set's copy of
    the scene, its MJCF, loads from anywhere on the machine that holds mogx)."""
    import mujoco
    from pathlib import Path

    child = mujoco.MjSpec.from_file(str(path))
    mesh_dir = Path(path).parent / (child.meshdir or "")
    for mesh in child.meshes:
        mesh.file = str((mesh_dir / mesh.file).resolve())
    return child


def mount_package_hand(spec, wrist, palm_name: str, body, prefix: str, rotation: np.ndarray, pos):
    """Attaches a package's hand (its root `body`, names prefixed) under the palm frame `palm_name` on the
    wrist and returns the attached root: the palm frame's z points down, out of the palm (mogx's palm
    frame); the package's frame is turned by `rotation` (3 x 3, package to palm frame) and placed at `pos`;
    the arm carries the hand's weight, as it does the Barrett's palm (gravity compensation)."""
    import mujoco

    palm = wrist.add_body(name=palm_name, quat=[0.0, 1.0, 0.0, 0.0], gravcomp=1.0)
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.asarray(rotation, float).ravel())
    root = palm.add_frame(pos=pos, quat=quat).attach_body(body, prefix, "")
    for b in spec.bodies:
        if b.name.startswith(prefix):
            b.gravcomp = 1.0
    return root
