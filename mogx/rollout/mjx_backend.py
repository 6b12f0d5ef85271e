"""The `mjx` backend: MuJoCo MJX, jax.vmap over scenes and lax.scan over ticks.

One compiled function per scene configuration runs a whole batch of grasps for a
fixed number of ticks (the longest any grasp of the scene can take); a grasp
that has ended (at t_end, or early once its outcome is decided) is frozen, so
it runs for exactly as many ticks as on `native`. The
final states come back to the host, where MuJoCo C's mj_forward completes them for the
engine's evaluation, as on `native`. Batches are sharded over all JAX
devices where there are several.

Two MJX implementations: `jax` (MJX-JAX, every candidate contact pair gets
constraint slots) and `warp` (MJX-Warp, backend `mjx-warp`: MuJoCo Warp kernels
with dynamic contacts, sized per world from the piles' own contact counts; a
world that overflows those sizes is flagged as diverged, never trusted).
"""

import functools
import time
from typing import Iterator, NamedTuple

import jax
import jax.numpy as jp
import mujoco
import numpy as np
from jax.sharding import Mesh, NamedSharding, PartitionSpec
from mujoco import mjx

from mogx.rollout import policy
from mogx.rollout.backend import Ended, Grasps
from mogx.rollout.config import GraspConfig
from mogx.rollout.jax_cache import use_compilation_cache
from mogx.rollout.scene_state import SceneLayout, clearance, diverged


def _overflowed(d) -> jax.Array:
    """MJX-Warp ran out of contact or constraint slots in this world: its contacts were cut.
    (MuJoCo Warp's per-world overflow bits; MJX-JAX has none, its slots are fixed.)"""
    overflow = getattr(d._impl, "overflow", None)
    return jp.asarray(False) if overflow is None else overflow != 0


IMPLS = ("jax", "warp")
# MuJoCo Warp's per-world contact and constraint capacity: twice what the most crowded settled
# pile has, plus room for the hand in the pile (at the closing's end it touches 6-9 objects of
# 50, measured in docs/journal.md); a world that still overflows is flagged, not trusted
WARP_CONTACT_MARGIN = 2.0
WARP_EXTRA_CONTACTS = 64


def warp_sizes(model: mujoco.MjModel, piles: np.ndarray) -> tuple[int, int]:
    """(contacts, constraint rows) per world for MJX-Warp, from the settled piles (qpos rows) in MuJoCo C
    (the hand is parked above them, as when a grasp starts)."""
    data = mujoco.MjData(model)
    most_contacts, most_rows = 0, 0
    for pile in piles:
        data.qpos[:] = pile
        mujoco.mj_forward(model, data)
        most_contacts, most_rows = max(most_contacts, data.ncon), max(most_rows, data.nefc)
    contacts = int(WARP_CONTACT_MARGIN * most_contacts) + WARP_EXTRA_CONTACTS
    return contacts, int(WARP_CONTACT_MARGIN * most_rows) + WARP_EXTRA_CONTACTS * _rows_per_contact(model)


def _rows_per_contact(model: mujoco.MjModel) -> int:
    """Constraint rows of the model's widest contact: 2 (condim - 1) on pyramidal cones, condim on elliptic."""
    condim = int(model.geom_condim.max())
    if condim == 1:
        return 1
    return 2 * (condim - 1) if model.opt.cone == mujoco.mjtCone.mjCONE_PYRAMIDAL else condim


class TickState(NamedTuple):
    """The scan's carry: one world's MJX data and what its grasp has done so far."""
    data: mjx.Data
    joints_before: jax.Array  # the hand joints when the closing stopped
    diverged: jax.Array
    over: jax.Array  # ended early: its outcome is decided
    n_ticks: jax.Array  # ticks simulated


class World(NamedTuple):
    """One grasp's inputs to the rollout (the Grasps' rows, as JAX arrays)."""
    qpos0: jax.Array
    ctrl0: jax.Array
    wrist: jax.Array  # (n_ticks, 4)
    finger_ctrl: jax.Array  # (n_ticks, finger actuators)
    t_close_end: jax.Array
    t_end: jax.Array


class Final(NamedTuple):
    """What comes back to the host of one world."""
    qpos: jax.Array
    qvel: jax.Array
    ctrl: jax.Array
    joints_before: jax.Array
    diverged: jax.Array
    n_ticks: jax.Array


# the state a grasp that has ended keeps; the rest of Data is derived from it by the next step
# (MJX-Warp shares contact arrays across worlds, so Data itself is never merged)
FROZEN_FIELDS = ("qpos", "qvel", "act", "ctrl", "qacc_warmstart", "time")


def rollout_one(model: mujoco.MjModel, layout: SceneLayout, config: GraspConfig, n_ticks: int, mx: mjx.Model,
                d0: mjx.Data, world: World) -> Final:
    """One grasp for n_ticks control ticks; it is frozen once it has ended, so it runs as many ticks as on
    native. `model`, `layout`, `config` and `n_ticks` are bound before jit (functools.partial)."""
    hand_qpos = jp.asarray(layout.hand_qpos)

    def substep(d, _):
        return mjx.step(mx, d), None

    def tick(state: TickState, t) -> tuple[TickState, None]:
        d = state.data
        # the opposition's target is ctrl0's throughout
        ctrl = d.ctrl.at[layout.wrist_ctrl].set(world.wrist[t]).at[layout.finger_ctrl].set(world.finger_ctrl[t])
        stepped, _ = jax.lax.scan(substep, d.replace(ctrl=ctrl), None, length=config.substeps)
        active = (t < world.t_end) & ~state.diverged & ~state.over
        bad = state.diverged | (active & (diverged(stepped.qpos, stepped.qvel, stepped.qacc, xp=jp)
                                          | _overflowed(stepped)))
        d = stepped.replace(**{f: jp.where(active, getattr(stepped, f), getattr(d, f)) for f in FROZEN_FIELDS})
        before = jp.where(active & (t == world.t_close_end - 1), d.qpos[hand_qpos], state.joints_before)
        decided = policy.outcome_decided(config.early_end, world.t_close_end, t + 1,
                                         *clearance(layout, model, stepped.geom_xpos[:, 2],
                                                    stepped.geom_xmat.reshape(-1, 9), stepped.qvel, xp=jp))
        return TickState(d, before, bad, state.over | (active & decided), state.n_ticks + active), None

    d = d0.replace(qpos=world.qpos0, ctrl=world.ctrl0)
    start = TickState(d, jp.zeros(len(layout.hand_qpos), d.qpos.dtype), jp.asarray(False), jp.asarray(False),
                      jp.asarray(0))
    end, _ = jax.lax.scan(tick, start, jp.arange(n_ticks))
    return Final(end.data.qpos, end.data.qvel, end.data.ctrl, end.joints_before, end.diverged, end.n_ticks)


def mesh_hulls(model: mujoco.MjModel, mx) -> dict:
    """mesh name -> (vertices, faces, faces without a finite normal) of each collision mesh's convex hull as
    MJX-JAX reads it (mx: mjx.put_model(model)). A face without a finite normal is degenerate, and turns
    MJX's contacts on that mesh to NaN."""
    return {model.mesh(i).name: (int(convex.vert.shape[0]), int(convex.face_normal.shape[0]),
                                 int((~np.isfinite(np.asarray(convex.face_normal))).any(1).sum()))
            for i, convex in enumerate(mx._impl.mesh_convex) if convex is not None}


def check_meshes(model: mujoco.MjModel, mx) -> None:
    """ValueError naming the collision meshes whose hull has degenerate faces (mesh_hulls; the Robotiq
    gripper's palm, docs/journal.md, "MJX on the Robotiq gripper"), so that such a scene is refused, not
    diverged."""
    bad = [name for name, (_, _, degenerate) in mesh_hulls(model, mx).items() if degenerate]
    if bad:
        raise ValueError(f"MJX reads the convex hull of mesh(es) {', '.join(bad)} with degenerate faces (normals "
                         f"not finite), which make its contacts NaN; run this scene on backend native")


class MjxBackend:
    def __init__(self, model: mujoco.MjModel, layout: SceneLayout, config: GraspConfig, batch_size: int,
                 n_ticks: int, piles: np.ndarray, impl: str = "jax"):
        if impl not in IMPLS:
            raise ValueError(f"unknown MJX implementation {impl!r}; valid: {', '.join(IMPLS)}")
        use_compilation_cache()
        self.model, self.batch_size, self.n_ticks, self.impl = model, batch_size, n_ticks, impl
        self.mx = mjx.put_model(model, impl=impl)
        if impl == "jax":
            check_meshes(model, self.mx)
        self.warp_sizes = warp_sizes(model, piles) if impl == "warp" else None
        self._d0 = {}
        devices = jax.devices()
        self.sharding = NamedSharding(Mesh(np.array(devices), ("batch",)), PartitionSpec("batch")) \
            if len(devices) > 1 else None
        one = functools.partial(rollout_one, model, layout, config, n_ticks)
        self._rollout = jax.jit(jax.vmap(one, in_axes=(None, None, 0)))

    def d0(self, width: int):
        """Fresh MJX data for a batch of `width` worlds: MJX-Warp sizes its contacts for all of them,
        MJX-JAX's data is the same for any width."""
        key = width if self.impl == "warp" else None
        if key not in self._d0:
            if self.impl == "warp":
                contacts, rows = self.warp_sizes
                self._d0[key] = mjx.make_data(self.model, impl="warp", naconmax=width * contacts, njmax=rows)
            else:
                self._d0[key] = mjx.make_data(self.model)
        return self._d0[key]

    def _width(self, n: int) -> int:
        n_dev = len(jax.devices())
        return -(-min(self.batch_size, n) // n_dev) * n_dev  # a multiple of the device count

    def _worlds(self, grasps: Grasps, idx: np.ndarray, d0) -> World:
        """The rollout's inputs for the grasps at idx (indices into the grasps)."""
        s = grasps.schedule
        world = World(jp.asarray(grasps.qpos0[idx], d0.qpos.dtype), jp.asarray(grasps.ctrl0[idx], d0.ctrl.dtype),
                      jp.asarray(grasps.wrist[idx, :self.n_ticks]), jp.asarray(grasps.finger_ctrl[idx, :self.n_ticks]),
                      jp.asarray(s["t_close_end"][idx]),
                      jp.asarray(s["t_end"][idx]))
        return jax.device_put(world, self.sharding) if self.sharding is not None else world

    def compile_seconds(self, grasps: Grasps) -> float:
        """Traces and compiles (or loads from the persistent cache) the rollout for this batch; runs nothing."""
        width = self._width(len(grasps))
        d0 = self.d0(width)
        worlds = self._worlds(grasps, np.zeros(width, np.int64), d0)
        start = time.perf_counter()
        self._rollout.lower(self.mx, d0, worlds).compile()
        return time.perf_counter() - start

    def rollout(self, grasps: Grasps) -> Iterator[Ended]:
        n = len(grasps)
        width = self._width(n)
        data = mujoco.MjData(self.model)
        for first in range(0, n, width):
            real = np.arange(first, min(first + width, n))
            idx = np.concatenate([real, np.full(width - len(real), real[-1])])  # pad: one compiled shape
            d0 = self.d0(width)
            end = self._rollout(self.mx, d0, self._worlds(grasps, idx, d0))
            qpos, qvel, ctrl = (np.asarray(a, np.float64) for a in (end.qpos, end.qvel, end.ctrl))
            before, bad, ticks = np.asarray(end.joints_before, np.float64), np.asarray(end.diverged), np.asarray(end.n_ticks)
            for i, g in enumerate(real):
                if not bad[i]:
                    data.qpos[:], data.qvel[:], data.ctrl[:] = qpos[i], qvel[i], ctrl[i]
                    mujoco.mj_forward(self.model, data)
                yield Ended(int(g), bool(bad[i]), int(ticks[i]), before[i], None if bad[i] else data)
