"""Bin scenes: the hand over a bin holding a pile of one object kind.

One compiled model serves every pile of a (kind, size, n_objects, bin): a pile
is just a qpos, dropped from random poses drawn from a seed and settled in
MuJoCo C. Settled piles are cached on disk as plain .npy arrays, keyed by a
hash of the compiled model and the seed, so a grasp starts from a settled pile
without settling it again.
"""

import dataclasses
import hashlib
import os
from pathlib import Path

import mujoco
import numpy as np

from mogx.models.hands.barrett import barrett_constants as bh
from mogx.models import kinds
from mogx.models import hands, wrist
from mogx.models.hand import BIN_BIT, HAND_BIT, OBJECT_BIT, set_hand_contact
from mogx.models.objects import ObjectModel, add_object, check_size, object_body_name, object_joint_name, object_model

N_OBJECTS_RANGE = (1, 200)
FLOOR_GEOM = "floor"
BIN_WALL_PREFIX = "bin_wall"  # + 0 .. 3
SOLVERS = {"newton": mujoco.mjtSolver.mjSOL_NEWTON, "cg": mujoco.mjtSolver.mjSOL_CG, "pgs": mujoco.mjtSolver.mjSOL_PGS}
CONES = {"pyramidal": mujoco.mjtCone.mjCONE_PYRAMIDAL, "elliptic": mujoco.mjtCone.mjCONE_ELLIPTIC}
CONDIMS = (None, 1, 3, 4, 6)  # of object_condim, hand_condim and bin_condim; None: the kind's own
OBJECT_COLLISION = dict(contype=OBJECT_BIT, conaffinity=OBJECT_BIT | HAND_BIT | BIN_BIT)
BIN_COLLISION = dict(contype=BIN_BIT, conaffinity=OBJECT_BIT | HAND_BIT)
MUJOCO_SPIN_ROLL_FRICTION = (0.005, 0.0001)  # MuJoCo's default torsional and rolling friction of a geom
PARK_HEIGHT_M = 0.40  # wrist height that keeps the open hand clear of any pile
SETTLE_MAX_S = 2.0
# physics step of every scene and grasp (GraspConfig.timestep_s sets a grasp's): 4 ms, with the
# contact and sleeping defaults below, gives the 2 ms step's outcomes (benchmarks/README.md,
# physics cost; tests/test_models.py checks every pile settles)
TIMESTEP_S = 0.004
SETTLE_SPEED_M_S = 0.02  # a pile is settled when no object moves faster than this
SETTLE_MIN_S = 0.3  # no pile is at rest before: the top layer of a drop is still falling
SETTLE_CHECK_STEPS = 25  # steps between two looks at the objects' speed (a look costs a pass over them)
# A pile is dropped from a grid of cells DROP_CELL_RADII object radii wide (neighbours start 5 % apart,
# so no two overlap whatever their orientation), inside the walls by DROP_WALL_GAP_M, each object
# jittered by up to DROP_JITTER of a cell so the layers do not stack in columns, and the lowest layer
# DROP_LIFT_M above the floor
DROP_CELL_RADII = 2.05
DROP_WALL_GAP_M = 0.004
DROP_JITTER = 0.02
DROP_LIFT_M = 0.005
SLOPE_PLATE_HALF_THICK_M = 0.005  # the sloped floor's plates: thick enough that no object tunnels through


@dataclasses.dataclass(frozen=True)
class BinConfig:
    """A square bin on the floor whose floor slopes down to a flat centre, like a bowl,
    so that a few dozen objects gather into a pile instead of one sparse layer.
    Lengths in metres. The open claw at the preshape (its finger joints up to 0.10-0.13 m from
    the palm axis, by spread) clears the default 0.32 m bin's walls at any wrist offset of the
    approach (tested); in smaller bins some grasps touch the walls (docs/journal.md)."""
    inner_m: float = 0.32
    wall_height_m: float = 0.09
    wall_thickness_m: float = 0.01
    flat_m: float = 0.10  # side of the flat centre of the floor
    slope_deg: float = 18.0  # incline of the floor from the flat centre to the walls
    # Sliding friction of the bin's floor and walls. MuJoCo takes the larger of a contact's two coefficients,
    # so at MuJoCo's default, 1.0, every object meets 1.0 on the bin whatever its own (mogx/models/objects.py),
    # and at SMOOTH_PLASTIC_FRICTION each meets its own. Kept at 1.0: the smooth bin moved the 22 basic kinds
    # and sizes by -18 to +10 points of success over 96 grasps each and put one under 10 % (docs/journal.md,
    # "The bin's friction"); the coins get a smooth bowl of their own (mogx.models.kinds)
    friction: float = 1.0

    def __post_init__(self):
        for name in ("inner_m", "wall_height_m", "wall_thickness_m", "flat_m"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"BinConfig.{name} must be a positive length in metres, got {value!r}")
        if not self.flat_m <= self.inner_m:
            raise ValueError(f"BinConfig.flat_m must be at most inner_m ({self.inner_m}), got {self.flat_m!r}")
        if not (np.isfinite(self.friction) and 0 <= self.friction <= 3):
            raise ValueError(f"BinConfig.friction must be in [0, 3], got {self.friction!r}")
        if not (np.isfinite(self.slope_deg) and 0 <= self.slope_deg <= 45):
            raise ValueError(f"BinConfig.slope_deg must be in [0, 45] deg, got {self.slope_deg!r}")
        if self.rim_above_slope_m <= 0.01:
            raise ValueError(f"BinConfig.wall_height_m ({self.wall_height_m}) must stand at least 1 cm above the "
                             f"sloped floor's edge ({self.wall_height_m - self.rim_above_slope_m:.3f} m)")

    @property
    def rim_above_slope_m(self) -> float:
        return self.wall_height_m - (self.inner_m - self.flat_m) / 2 * np.tan(np.deg2rad(self.slope_deg))


# GraspIt!'s plastic on metal and on glass (src/material.cpp, from the CRC handbook), the lowest of its
# plastic pairs: a smooth plastic bin, against which each object meets its own friction
SMOOTH_PLASTIC_FRICTION = 0.2
# The bin of each size. 50 small objects (25 mm) in the 0.32 m bin pile only 5 cm deep, half
# the claw's 10 cm, so the claw stands on the bin floor with its palm above the pile; a bin
# scaled with them (0.26 m: 0.81 of 0.32 m, as 25 mm is 0.78 of 32 mm) piles them about as deep
# as 50 large ones (docs/journal.md, "A bin for the small sizes").
SMALL_BIN = BinConfig(inner_m=0.26, flat_m=0.08)
# a bowl for the smallest light objects (mogx.models.kinds gives it to the peanuts and coins): the open
# claw (finger joints 0.10-0.13 m from the palm axis) touches its walls on the way in, as a hand reaching
# into a bowl does
BOWL_BIN = BinConfig(inner_m=0.20, flat_m=0.06)
# The coins' bowl: a smooth plastic bowl whose floor slopes at 25 deg (tan 25 deg = 0.47, above the
# coin's own friction of 0.4), so that they slide to its centre and heap up
COIN_BOWL = dataclasses.replace(BOWL_BIN, slope_deg=25.0, friction=SMOOTH_PLASTIC_FRICTION)
# Heaping bowls for the hands smaller than the BarrettHand (Hand.kind_settings in mogx/models/hands): 50
# objects spread one or two layers deep over the bins above, and the Shadow hand's and the Robotiq's fingers,
# open, stand on the floor with the palm above the pile (benchmarks/trace_grasp.py); a smooth bowl whose floor
# slopes at 30 deg heaps them under the hand, as the bowl of the paper's human demonstrations held 30-50.
# Its walls stand 12 cm so that a heap on a 30 deg slope stays in (6.8 cm above the slope's edge).
HEAP_BOWL = BinConfig(inner_m=0.24, flat_m=0.06, slope_deg=30.0, wall_height_m=0.12, friction=SMOOTH_PLASTIC_FRICTION)
NARROW_HEAP_BOWL = dataclasses.replace(HEAP_BOWL, inner_m=0.20)  # the Shadow hand's fingertips reach its walls
# 50 small cones lie one layer deep in the small sizes' bin: 16.5 of them within 6 cm of its centre, the
# highest centre there 16 mm up (mean of 2 settled piles; benchmarks/results/pile_shape_small_pointed.json,
# `python benchmarks/pile_shape.py`). Two containers put more of them under a hand:
# a steep smooth funnel, whose 45 deg floor is steeper than their friction angle (tan 35 deg = 0.7), so that
# they slide together at its centre (33 within 6 cm, centres up to 44 mm), for the Robotiq's pinch;
FUNNEL_BOWL = BinConfig(inner_m=0.20, flat_m=0.04, slope_deg=45.0, wall_height_m=0.12, friction=SMOOTH_PLASTIC_FRICTION)
# and a small flat tray with low walls that the Shadow hand's claw spans (23.5 within 6 cm, one layer still):
# its palm, reaching 0.141 m behind its axis, rests over the 6 cm rim, as a hand reaching into a small box
# does, with 12-44 of the 50 inside its claw as it closes (0-6 in the small sizes' bin; trace_grasp.py)
TRAY = BinConfig(inner_m=0.16, flat_m=0.16, slope_deg=0.0, wall_height_m=0.06)
# The bins by name: mogx.models.kinds gives the kinds and sizes with a bin of their own theirs
BINS = {"large": BinConfig(), "small": SMALL_BIN, "bowl": BOWL_BIN, "coin_bowl": COIN_BOWL, "heap": HEAP_BOWL,
        "narrow_heap": NARROW_HEAP_BOWL, "funnel": FUNNEL_BOWL, "tray": TRAY}


def bin_settings(name: str) -> dict:
    """A bin of BINS as named settings (`bin.FIELD`: value), as a hand's kind settings give a bin."""
    return {f"bin.{field.name}": getattr(BINS[name], field.name) for field in dataclasses.fields(BinConfig)}


def size_bin(size: str) -> BinConfig:
    """The bin of objects of a size: the small sizes' bin scaled with them, else the large bin."""
    return SMALL_BIN if size == "small" else BINS["large"]


def default_bin(kind: str, size: str) -> BinConfig:
    """The bin of a kind and size: its own (mogx.models.kinds), else its size's."""
    name = kinds.kind_bin(kind, size)
    return size_bin(size) if name is None else BINS[name]


@dataclasses.dataclass(frozen=True)
class SceneConfig:
    """What a scene is made of: which objects, how many, in which bin."""
    kind: str = "sphere"
    size: str = "large"
    n_objects: int = 50  # the brief's fullest bin: a deeper pile holds more in the hand (measured)
    bin: BinConfig | None = None  # None: the kind's own or its size's (default_bin); read it as bin_config
    timestep_s: float = TIMESTEP_S
    # material and size levers (None: the kind's own, mogx/models/objects.py)
    size_m: float | None = None  # a basic shape's characteristic length instead of its size's
    object_friction: float | None = None  # sliding friction of the objects (MuJoCo takes the larger of a pair's)
    object_solref_s: float | None = None  # contact time constant of the objects (s): larger is softer
    hand_friction: float = 1.0  # sliding friction of the hand's links (MuJoCo's default)
    wrist_push_n: float = wrist.PUSH_LIMIT_N  # the most the arm pushes down into a pile, beyond the hand's weight
    finger_stall_nm: float = bh.FINGER_STALL_NM  # a finger motor's stall torque, proximal-equivalent
    breakaway_nm: float = bh.BREAKAWAY_NM  # the TorqueSwitch's breakaway: the most the proximal link pushes
    hand_solref_s: float = bh.HAND_SOLREF_S  # contact time constant of the hand's links (s): larger is softer
    # Contact dimensionality (1, 3, 4 or 6; None: the kind's own, ObjectModel.kind_condim). A contact
    # takes the larger of its two geoms', so the defaults, object_condim=3 with hand_condim=None,
    # keep every hand-object contact the kind's own and drop the torsional and rolling friction
    # of the pile's contacts among its objects and with the bin (the levers of benchmarks/README.md,
    # physics cost); bin_condim=None would keep them against the bin
    object_condim: int | None = 3
    hand_condim: int | None = None
    bin_condim: int | None = 3  # MuJoCo's default
    # MuJoCo's constraint solver. MuJoCo C stops at the tolerance long before the iteration caps;
    # MJX needs the line search room to converge to the same answer (measured: 10 line-search
    # steps drift by mm).
    solver: str = "newton"  # newton, cg or pgs
    cone: str = "pyramidal"  # friction cone: pyramidal or elliptic
    solver_iterations: int = 50
    ls_iterations: int = 50
    tolerance: float = 1e-8  # MuJoCo's default
    # MuJoCo's sleeping islands: a tree whose velocities stay under this for a while is frozen
    # until a contact with something awake wakes its whole island (None: nothing sleeps). MuJoCo's
    # default, 0.001 m/s, lets almost nothing in a jostled pile sleep; 0.01 does (the levers).
    # MJX has no sleeping islands: its backends run the scene awake (rollout.engine.backend_scene)
    sleep_tolerance: float | None = 0.01
    hand: str = hands.DEFAULT  # the mounted hand: a name in mogx.models.hands.NAMES

    def __post_init__(self):
        check_size(self.kind, self.size)
        hand = hands.hand(self.hand)  # checks the name
        for name in {"finger_stall_nm", "breakaway_nm"} - set(hand.scene_settings):
            if getattr(self, name) != SCENE_DEFAULTS[name]:
                raise ValueError(f"SceneConfig.{name} is a lever of the BarrettHand's drive; hand {self.hand!r} "
                                 f"has no such setting")
        self.object()  # checks size_m against the kind
        # (name, lo, hi, may be None); 150 N: a UR5e's default protective stop force
        for name, lo, hi, optional in (("object_friction", 0.0, 3.0, True), ("object_solref_s", 0.001, 0.1, True),
                                       ("hand_friction", 0.0, 3.0, False), ("wrist_push_n", 0.5, 150.0, False),
                                       ("finger_stall_nm", 0.05, 5.0, False), ("breakaway_nm", 0.0, 5.0, False),
                                       ("hand_solref_s", 0.001, 0.1, False)):
            value = getattr(self, name)
            if not ((optional and value is None) or (isinstance(value, (int, float)) and lo <= value <= hi)):
                raise ValueError(f"SceneConfig.{name} must be {'None or ' if optional else ''}in [{lo}, {hi}], "
                                 f"got {value!r}")
        if self.breakaway_nm > self.finger_stall_nm:  # the clutch could never slip: no TorqueSwitch
            raise ValueError(f"SceneConfig.breakaway_nm ({self.breakaway_nm:.4g}) must be at most finger_stall_nm "
                             f"({self.finger_stall_nm}), so that a stopped proximal link lets the distal close; "
                             f"set both (the defaults: {bh.FINGER_STALL_NM} and {bh.BREAKAWAY_NM:.4g} N m)")
        for name, choices in (("solver", SOLVERS), ("cone", CONES), ("object_condim", CONDIMS),
                              ("hand_condim", CONDIMS), ("bin_condim", CONDIMS)):
            if getattr(self, name) not in choices:
                raise ValueError(f"SceneConfig.{name} must be one of {', '.join(map(str, choices))}, "
                                 f"got {getattr(self, name)!r}")
        for name in ("solver_iterations", "ls_iterations"):
            value = getattr(self, name)
            if not (isinstance(value, (int, np.integer)) and 1 <= value <= 1000):
                raise ValueError(f"SceneConfig.{name} must be an integer in [1, 1000], got {value!r}")
        if not (isinstance(self.tolerance, (int, float)) and 0 <= self.tolerance <= 1e-2):
            raise ValueError(f"SceneConfig.tolerance must be in [0, 0.01], got {self.tolerance!r}")
        if not (self.sleep_tolerance is None or (isinstance(self.sleep_tolerance, (int, float))
                                                 and 0 < self.sleep_tolerance <= 1.0)):
            raise ValueError(f"SceneConfig.sleep_tolerance must be None or in (0, 1], got {self.sleep_tolerance!r}")
        lo, hi = N_OBJECTS_RANGE
        if not (isinstance(self.n_objects, (int, np.integer)) and lo <= self.n_objects <= hi):
            raise ValueError(f"n_objects must be an integer in [{lo}, {hi}], got {self.n_objects!r}")
        if not (np.isfinite(self.timestep_s) and 0 < self.timestep_s <= 0.01):
            raise ValueError(f"timestep_s must be in (0, 0.01] s, got {self.timestep_s!r}")

    @property
    def bin_config(self) -> BinConfig:
        """The bin of this scene: `bin`, or the kind and size's own. Read, not stored, so that a
        scene replaced with another kind or size gets that one's bin."""
        return default_bin(self.kind, self.size) if self.bin is None else self.bin

    @property
    def hand_model(self):
        """The mounted hand's description (mogx.models.hand.Hand)."""
        return hands.hand(self.hand)

    def object(self) -> ObjectModel:
        """The object of this scene, with its material levers applied."""
        model = object_model(self.kind, self.size, self.size_m)
        changes = {}
        if self.object_friction is not None:
            changes["friction"] = float(self.object_friction)
        if self.object_solref_s is not None:
            changes["solref"] = (float(self.object_solref_s), 1.0)
        if self.object_condim is not None:
            changes["condim_override"] = int(self.object_condim)
        return dataclasses.replace(model, **changes)


SCENE_DEFAULTS = {f.name: f.default for f in dataclasses.fields(SceneConfig)}


def object_body_names(n_objects: int) -> list[str]:
    return [object_body_name(i) for i in range(n_objects)]


def _add_bin(spec: mujoco.MjSpec, b: BinConfig, condim: int) -> None:
    collision = dict(BIN_COLLISION, condim=condim, friction=[b.friction, *MUJOCO_SPIN_ROLL_FRICTION])
    # a plane collides everywhere; its size is what is drawn (1 m each way) and the grid spacing
    spec.worldbody.add_geom(name=FLOOR_GEOM, type=mujoco.mjtGeom.mjGEOM_PLANE, size=[1, 1, 0.05],
                            rgba=(0.8, 0.8, 0.8, 1), **collision)
    h, t, w = b.wall_height_m / 2, b.wall_thickness_m / 2, b.inner_m / 2
    for i, (x, y, sx, sy) in enumerate([(w + t, 0, t, w + 2 * t), (-w - t, 0, t, w + 2 * t),
                                        (0, w + t, w, t), (0, -w - t, w, t)]):
        spec.worldbody.add_geom(name=f"{BIN_WALL_PREFIX}{i}", type=mujoco.mjtGeom.mjGEOM_BOX, pos=[x, y, h],
                                size=[sx, sy, h], rgba=(0.55, 0.4, 0.3, 1), **collision)
    if b.slope_deg == 0 or b.flat_m >= b.inner_m:
        return
    # four plates rising from the flat centre to the walls; their top faces meet the floor
    slope, half_thick = np.deg2rad(b.slope_deg), SLOPE_PLATE_HALF_THICK_M
    run = w - b.flat_m / 2
    normal_up = np.array([-np.sin(slope), 0.0, np.cos(slope)])
    center = np.array([(b.flat_m / 2 + w) / 2, 0.0, run * np.tan(slope) / 2]) - half_thick * normal_up
    for i, yaw in enumerate(np.arange(4) * np.pi / 2):
        rz = np.array([[np.cos(yaw), -np.sin(yaw), 0], [np.sin(yaw), np.cos(yaw), 0], [0, 0, 1]])
        quat = np.zeros(4)
        mujoco.mju_mulQuat(quat, [np.cos(yaw / 2), 0, 0, np.sin(yaw / 2)], [np.cos(-slope / 2), 0, np.sin(-slope / 2), 0])
        spec.worldbody.add_geom(name=f"bin_slope{i}", type=mujoco.mjtGeom.mjGEOM_BOX, pos=rz @ center, quat=quat,
                                size=[run / np.cos(slope) / 2, w, half_thick], rgba=(0.6, 0.45, 0.33, 1),
                                **collision)


def add_hand(spec: mujoco.MjSpec, config: SceneConfig, condim: int = 3) -> None:
    """Mounts the scene's hand on the wrist carriage, palm down, with its links' contact levers
    (`condim`: their contact dimensionality, the kind's own in a scene)."""
    hand = config.hand_model
    hand.build(spec, wrist.add_wrist(spec, hand.wrist_prefix, config.wrist_push_n), config)
    set_hand_contact(spec, config.hand_friction, config.hand_solref_s, condim)


def build_spec(config: SceneConfig) -> mujoco.MjSpec:
    """The scene as an MjSpec: floor, bin, hand parked above, n objects (poses set per pile)."""
    spec = mujoco.MjSpec()
    spec.modelname = f"mogx_{config.kind}_{config.size}_{config.n_objects}"
    spec.compiler.degree = False
    spec.option.timestep = config.timestep_s
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.solver = SOLVERS[config.solver]
    spec.option.cone = CONES[config.cone]
    spec.option.iterations = config.solver_iterations
    spec.option.ls_iterations = config.ls_iterations
    spec.option.tolerance = config.tolerance
    if config.sleep_tolerance is not None:
        spec.option.enableflags |= mujoco.mjtEnableBit.mjENBL_SLEEP
        spec.option.sleep_tolerance = config.sleep_tolerance
    spec.visual.global_.offwidth, spec.visual.global_.offheight = 1280, 960  # the largest picture drawn
    # Fixed scene statistics: the placeholder object poses would otherwise set the
    # extent (and with it the camera's clipping planes) from where objects start.
    spec.stat.extent, spec.stat.center, spec.stat.meansize = 0.8, [0, 0, 0.2], 0.02
    spec.worldbody.add_light(pos=[0, -0.3, 1.2], dir=[0, 0.25, -1], diffuse=[0.8, 0.8, 0.8])
    spec.worldbody.add_camera(name="side", pos=[0.45, -0.5, 0.5], xyaxes=[0.743, 0.669, 0, -0.329, 0.366, 0.871])
    model = config.object()

    def own(condim):  # a condim setting; None: the kind's own
        return model.kind_condim if condim is None else condim

    _add_bin(spec, config.bin_config, condim=own(config.bin_condim))
    add_hand(spec, config, own(config.hand_condim))
    for i in range(config.n_objects):
        add_object(spec, model, i, pos=[0, 0, 1 + i], quat=[1, 0, 0, 0], collision=OBJECT_COLLISION)
    spec.add_key(name="home")  # the parked hand; its values are set by home_spec
    return spec


def home_spec(config: SceneConfig) -> mujoco.MjSpec:
    """build_spec with its "home" keyframe filled in: the hand parked above the bin, its servos
    holding it there. (The keyframe needs the compiled qpos layout, hence the first compile.)"""
    spec = build_spec(config)
    model = spec.compile()
    park = np.zeros(model.nu)
    wrist_z = wrist.joint_names(config.hand_model.wrist_prefix)[2]
    park[model.actuator(wrist_z).id] = PARK_HEIGHT_M
    qpos = model.qpos0.copy()
    qpos[model.jnt_qposadr[model.joint(wrist_z).id]] = PARK_HEIGHT_M
    spec.keys[0].qpos, spec.keys[0].ctrl = qpos, park
    return spec


def compile_scene(config: SceneConfig) -> mujoco.MjModel:
    """Compiles the scene; its "home" keyframe parks the hand above the bin."""
    return home_spec(config).compile()


def scene_xml(config: SceneConfig) -> str:
    """The compiled scene as MJCF text, keyframe included (for export and for data sets)."""
    spec = home_spec(config)
    spec.compile()
    return spec.to_xml()


def drop_poses(config: SceneConfig, seed: int) -> np.ndarray:
    """(n, 7) free-joint poses (pos, quat) on a jittered grid above the bin floor."""
    rng = np.random.default_rng(seed)
    radius = config.object().radius_m
    cell = DROP_CELL_RADII * radius
    per_row = max(1, int((config.bin_config.inner_m - DROP_WALL_GAP_M) // cell))
    per_layer = per_row * per_row
    order = rng.permutation(per_layer * (config.n_objects // per_layer + 1))[: config.n_objects]
    poses = np.zeros((config.n_objects, 7))
    for i, slot in enumerate(np.sort(order)):
        layer, within = divmod(int(slot), per_layer)
        row, col = divmod(within, per_row)
        jitter = rng.uniform(-DROP_JITTER, DROP_JITTER, 2) * cell
        poses[i, 0] = (col + 0.5) * cell - per_row * cell / 2 + jitter[0]
        poses[i, 1] = (row + 0.5) * cell - per_row * cell / 2 + jitter[1]
        poses[i, 2] = radius + DROP_LIFT_M + layer * cell
        quat = rng.normal(size=4)
        poses[i, 3:] = quat / np.linalg.norm(quat)
    return poses


def object_qpos_slice(model: mujoco.MjModel) -> slice:
    """The qpos range of the objects' free joints (they come after the hand)."""
    first = model.jnt_qposadr[model.joint(object_joint_name(0)).id]
    return slice(first, model.nq)


def settle(model: mujoco.MjModel, config: SceneConfig, seed: int) -> tuple[np.ndarray, float | None]:
    """Drops a pile and steps it until it rests, at most SETTLE_MAX_S: (qpos, the time it came
    to rest in s, or None if it was still moving then)."""
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    data.qpos[object_qpos_slice(model)] = drop_poses(config, seed).ravel()
    mujoco.mj_forward(model, data)
    obj_dofs = slice(model.jnt_dofadr[model.joint(object_joint_name(0)).id], model.nv)
    min_steps = int(SETTLE_MIN_S / model.opt.timestep)
    rested_s = None
    for step in range(int(SETTLE_MAX_S / model.opt.timestep)):
        mujoco.mj_step(model, data)
        if step > min_steps and step % SETTLE_CHECK_STEPS == 0:
            speed = np.abs(data.qvel[obj_dofs]).reshape(-1, 6)[:, :3].max()
            if speed < SETTLE_SPEED_M_S:
                rested_s = float(data.time)
                break
    warnings = int(data.warning.number.sum())
    if warnings or not np.isfinite(data.qpos).all():
        raise RuntimeError(f"pile {config} seed {seed} did not settle cleanly ({warnings} MuJoCo warnings)")
    data.qvel[:] = 0.0
    return data.qpos.copy(), rested_s


def cache_dir(name: str = "piles") -> Path:
    """$MOGX_CACHE/name (default ~/.cache/mogx/name): settled piles, compiled MJX programs."""
    return Path(os.environ.get("MOGX_CACHE", Path.home() / ".cache" / "mogx")) / name


def model_hash(model: mujoco.MjModel) -> str:
    """A content hash of the compiled model (its saved MJB bytes)."""
    buffer = np.zeros(mujoco.mj_sizeModel(model), dtype=np.uint8)
    mujoco.mj_saveModel(model, None, buffer)
    return hashlib.sha256(buffer.tobytes()).hexdigest()[:16]


def settled_piles(model: mujoco.MjModel, config: SceneConfig, seeds) -> np.ndarray:
    """(len(seeds), nq) settled qpos, from the on-disk cache where present."""
    root = cache_dir() / f"{config.kind}_{config.size}_{config.n_objects}_{model_hash(model)}"
    root.mkdir(parents=True, exist_ok=True)
    piles = []
    for seed in seeds:
        path = root / f"seed{int(seed)}.npy"
        if path.exists():
            piles.append(np.load(path, allow_pickle=False))
            continue
        qpos, _ = settle(model, config, int(seed))
        tmp = path.with_suffix(f".tmp{os.getpid()}.npy")
        np.save(tmp, qpos, allow_pickle=False)
        os.replace(tmp, path)  # atomic: a half-written pile is never read
        piles.append(qpos)
    return np.stack(piles)
