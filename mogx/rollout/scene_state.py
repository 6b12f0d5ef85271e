"""Where things live in a compiled scene, and a grasp's starting state (numpy)."""

import dataclasses

import mujoco
import numpy as np

from mogx.models import barrett_constants as bh
from mogx.models.barrett import HAND_BIT, OBJECT_BIT
from mogx.models.objects import object_joint_name
from mogx.models.scene import SceneConfig, object_body_names, object_qpos_slice


@dataclasses.dataclass(frozen=True)
class SceneLayout:
    """Indices into qpos, ctrl and sensordata of one compiled scene, and its fixed heights."""
    n_objects: int
    wrist_qpos: np.ndarray  # (4,) x, y, z, yaw
    wrist_dof: np.ndarray
    hand_qpos: np.ndarray  # (8,) the joint angles stored per grasp, in bh.HAND_JOINTS order
    motor_qpos: np.ndarray  # (3,)
    proximal_qpos: np.ndarray
    distal_qpos: np.ndarray
    spread_qpos: np.ndarray  # (2,)
    wrist_ctrl: np.ndarray  # (4,)
    finger_ctrl: np.ndarray  # (3,)
    spread_ctrl: int
    object_bodies: np.ndarray  # (n,)
    hand_geoms: np.ndarray  # the hand's collision geoms
    object_geoms: np.ndarray
    object_qpos: slice
    object_dof: slice
    tactile_adr: np.ndarray  # (96,)
    strain_adr: np.ndarray  # (3, 3) torque sensor components
    palm_body: int
    rim_z: float
    bin_half_inner_m: float
    tip_below_wrist_m: float  # wrist height above the lowest fingertip at the preshape

    @classmethod
    def of(cls, model: mujoco.MjModel, config: SceneConfig, preshape_rad: float) -> "SceneLayout":
        qadr = lambda name: model.jnt_qposadr[model.joint(name).id]
        sensor = lambda name: model.sensor_adr[model.sensor(name).id]
        tactile = [model.sensor_adr[i] for i in range(model.nsensor)
                   if model.sensor(i).name.startswith(bh.TACTILE_PREFIX)]
        first_obj_dof = model.jnt_dofadr[model.joint(object_joint_name(0)).id]
        layout = cls(
            n_objects=config.n_objects,
            wrist_qpos=np.array([qadr(n) for n in bh.WRIST_JOINTS]),
            wrist_dof=np.array([model.jnt_dofadr[model.joint(n).id] for n in bh.WRIST_JOINTS]),
            hand_qpos=np.array([qadr(n) for n in bh.HAND_JOINTS]),
            motor_qpos=np.array([qadr(n) for n in bh.MOTOR_JOINTS]),
            proximal_qpos=np.array([qadr(n) for n in bh.PROXIMAL_JOINTS]),
            distal_qpos=np.array([qadr(n) for n in bh.DISTAL_JOINTS]),
            spread_qpos=np.array([qadr(n) for n in bh.SPREAD_JOINTS]),
            wrist_ctrl=np.array([model.actuator(n).id for n in bh.WRIST_JOINTS]),
            finger_ctrl=np.array([model.actuator(n).id for n in bh.FINGER_ACTUATORS]),
            spread_ctrl=model.actuator(bh.SPREAD_ACTUATOR).id,
            object_bodies=np.array([model.body(n).id for n in object_body_names(config.n_objects)]),
            hand_geoms=np.flatnonzero(model.geom_contype == HAND_BIT),
            object_geoms=np.flatnonzero(model.geom_contype == OBJECT_BIT),
            object_qpos=object_qpos_slice(model),
            object_dof=slice(first_obj_dof, model.nv),
            tactile_adr=np.array(tactile),
            strain_adr=np.array([[sensor(n) + i for i in range(3)] for n in bh.STRAIN_SENSORS]),
            palm_body=model.body(bh.PALM_BODY).id,
            rim_z=config.bin_config.wall_height_m,
            bin_half_inner_m=config.bin_config.inner_m / 2,
            tip_below_wrist_m=0.0,
        )
        if (model.geom_type[layout.hand_geoms] != mujoco.mjtGeom.mjGEOM_BOX).any():
            raise ValueError("clearance() takes the hand's collision geoms to be boxes; the model has others")
        return dataclasses.replace(layout, tip_below_wrist_m=_tip_below_wrist(model, layout, preshape_rad))


# below the tip sites and the distal joint axes the links reach a half thickness further (the proximal's
# 10 mm, bh.PROXIMAL_HALF_THICK_M, the thicker), and 2 mm to spare
TIP_CLEARANCE_M = bh.PROXIMAL_HALF_THICK_M + 0.002


def _tip_below_wrist(model, layout: SceneLayout, preshape_rad: float) -> float:
    """Wrist height above the lowest point of the fingers at the preshape, any spread."""
    data = mujoco.MjData(model)
    lowest = 0.0
    for spread in np.linspace(0, np.pi, 5):
        data.qpos[:] = model.qpos0
        set_hand_pose(layout, data.qpos, 0.0, 0.0, 1.0, 0.0, spread, preshape_rad)
        mujoco.mj_kinematics(model, data)
        tips = [data.site(n).xpos[2] for n in bh.TIP_SITES]
        distal_axes = [data.xanchor[model.joint(n).id][2] for n in bh.DISTAL_JOINTS]
        lowest = max(lowest, 1.0 - min(tips + distal_axes))
    return lowest + TIP_CLEARANCE_M


def set_hand_pose(layout: SceneLayout, qpos: np.ndarray, x, y, z, yaw, spread, flex) -> None:
    """Writes a wrist pose and a free-closing finger pose into qpos (in place)."""
    qpos[layout.wrist_qpos] = (x, y, z, yaw)
    qpos[layout.spread_qpos] = spread
    qpos[layout.motor_qpos] = flex
    qpos[layout.proximal_qpos] = flex
    qpos[layout.distal_qpos] = flex * bh.DISTAL_RATIO


def object_positions(layout: SceneLayout, qpos: np.ndarray) -> np.ndarray:
    """(..., n, 3) object centres from (..., nq) qpos rows (their free joints' positions)."""
    free = qpos[..., layout.object_qpos]
    return free.reshape(free.shape[:-1] + (layout.n_objects, 7))[..., :3]


def pile_top_z(layout: SceneLayout, pile_qpos: np.ndarray, object_radius_m: float) -> np.ndarray:
    """Height of the highest object top of each pile (m)."""
    return object_positions(layout, pile_qpos)[..., 2].max(axis=-1) + object_radius_m


def initial_state(layout: SceneLayout, model, pile_qpos: np.ndarray, plan_row: dict, hover_z: float,
                  preshape_rad: float) -> tuple[np.ndarray, np.ndarray]:
    """(qpos, ctrl) of a grasp at the start of its descent, hand over the pile."""
    qpos = pile_qpos.copy()
    set_hand_pose(layout, qpos, plan_row["x_m"], plan_row["y_m"], hover_z, plan_row["yaw_rad"],
                  plan_row["spread_rad"], preshape_rad)
    ctrl = np.zeros(model.nu)
    ctrl[layout.wrist_ctrl] = (plan_row["x_m"], plan_row["y_m"], hover_z, plan_row["yaw_rad"])
    ctrl[layout.finger_ctrl] = preshape_rad
    ctrl[layout.spread_ctrl] = plan_row["spread_rad"]
    return qpos, ctrl


def outside_bin(layout: SceneLayout, object_pos: np.ndarray) -> np.ndarray:
    """Per object (rows of (..., n, 3) centres), whether its centre lies outside the bin's inner square."""
    return (np.abs(object_pos[..., :2]) > layout.bin_half_inner_m).any(axis=-1)


# MuJoCo's own bound on a state value (mjMAXVAL in mjmodel.h, "maximum value in qpos, qvel, qacc"):
# past it MuJoCo C warns and resets the simulation
DIVERGED_LIMIT = 1e10


def diverged(qpos, qvel, qacc, xp=np):
    """Per row: non-finite or past DIVERGED_LIMIT anywhere in qpos, qvel or qacc (numpy, or xp=jax.numpy)."""
    bad = lambda a: ~xp.isfinite(a).all(axis=-1) | (xp.abs(xp.nan_to_num(a, nan=0.0)) > DIVERGED_LIMIT).any(axis=-1)
    return bad(qpos) | bad(qvel) | bad(qacc)


def clearance(layout: SceneLayout, model, geom_z, geom_xmat, qvel):
    """(lowest point of the hand, highest object top, fastest object's speed), from geom centre
    heights (..., ngeom), orientations (..., ngeom, 9) and qvel (..., nv); numpy or JAX arrays alike.
    The hand's links are boxes, so their lowest corners are exact; objects count by bounding sphere."""
    hand = layout.hand_geoms
    vertical = geom_xmat[..., hand, 6:9]  # the world z row of each box's rotation
    half = model.geom_size[hand]
    hand_bottom = (geom_z[..., hand] - (abs(vertical) * half).sum(axis=-1)).min(axis=-1)
    objects_top = (geom_z[..., layout.object_geoms] + model.geom_rbound[layout.object_geoms]).max(axis=-1)
    v = qvel[..., layout.object_dof]
    v = v.reshape(v.shape[:-1] + (layout.n_objects, 6))[..., :3]
    return hand_bottom, objects_top, ((v * v).sum(axis=-1) ** 0.5).max(axis=-1)
