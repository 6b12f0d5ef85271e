"""The `mjx` backend: MuJoCo MJX, jax.vmap over scenes and lax.scan over ticks.

One compiled function per scene configuration runs a whole batch of grasps for a
fixed number of ticks (the longest any grasp of the scene can take); a grasp
that has ended (at t_end, or early once its outcome is decided) is frozen, so
it runs for exactly as many ticks as on `native`. The
final states come back to the host and are evaluated by the same numpy code as
on `native`, after an mj_forward in MuJoCo C. Batches are sharded over all JAX
devices where there are several.

Two MJX implementations: `jax` (MJX-JAX, every candidate contact pair gets
constraint slots) and `warp` (MJX-Warp, backend `mjx-warp`: MuJoCo Warp kernels
with dynamic contacts, sized per world from the piles' own contact counts; a
world that overflows those sizes is flagged as diverged, never trusted).
"""

import time

import jax
import jax.numpy as jp
import mujoco
import numpy as np
from jax.sharding import Mesh, NamedSharding, PartitionSpec
from mujoco import mjx

from mogx.models.scene import cache_dir
from mogx.rollout import policy
from mogx.rollout.evaluate import evaluate
from mogx.rollout.scene_state import clearance


def _diverged(d) -> jax.Array:
    bad = lambda a: ~jp.isfinite(a).all() | (jp.abs(jp.nan_to_num(a)) > 1e10).any()
    return bad(d.qpos) | bad(d.qvel) | bad(d.qacc)


def _overflowed(d) -> jax.Array:
    """MJX-Warp ran out of contact or constraint slots in this world: its contacts were cut.
    (MuJoCo Warp's per-world overflow bits; MJX-JAX has none, its slots are fixed.)"""
    overflow = getattr(d._impl, "overflow", None)
    return jp.asarray(False) if overflow is None else overflow != 0


def use_compilation_cache() -> None:
    """A persistent JAX compilation cache in $MOGX_CACHE/jax, unless one is configured:
    a scene configuration compiles once per machine, not once per process."""
    if jax.config.jax_compilation_cache_dir is None:
        jax.config.update("jax_compilation_cache_dir", str(cache_dir("jax")))
        jax.config.update("jax_persistent_cache_min_compile_time_secs", 1.0)


IMPLS = ("jax", "warp")
# MuJoCo Warp's per-world contact and constraint capacity: twice what the most crowded settled
# pile has, plus room for the hand in the pile (at the closing's end it touches 6-9 objects of
# 50, measured in docs/rollout.md); a world that still overflows is flagged, not trusted
WARP_CONTACT_MARGIN = 2.0
WARP_EXTRA_CONTACTS = 64


def warp_sizes(engine) -> tuple[int, int]:
    """(contacts, constraint rows) per world for MJX-Warp, from the engine's settled piles in MuJoCo C
    (the hand is parked above them, as when a grasp starts)."""
    model, data = engine.model, mujoco.MjData(engine.model)
    most_contacts, most_rows = 0, 0
    for pile in engine.piles:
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


class MjxRunner:
    def __init__(self, engine, impl: str = "jax"):
        if impl not in IMPLS:
            raise ValueError(f"unknown MJX implementation {impl!r}; valid: {', '.join(IMPLS)}")
        use_compilation_cache()
        self.engine, self.impl = engine, impl
        layout, config = engine.layout, engine.config
        self.mx = mjx.put_model(engine.model, impl=impl)
        self.n_ticks = policy.max_ticks(config, layout.tip_below_wrist_m, layout.rim_z, engine.pile_top)
        self.warp_sizes = warp_sizes(engine) if impl == "warp" else None
        self._d0 = {}
        devices = jax.devices()
        self.sharding = NamedSharding(Mesh(np.array(devices), ("batch",)), PartitionSpec("batch")) \
            if len(devices) > 1 else None
        self._rollout = jax.jit(jax.vmap(self._rollout_one, in_axes=(None, None, 0, 0, 0, 0, 0)))

    def d0(self, width: int):
        """Fresh MJX data for a batch of `width` worlds: MJX-Warp sizes its contacts for all of them,
        MJX-JAX's data is the same for any width."""
        key = width if self.impl == "warp" else None
        if key not in self._d0:
            if self.impl == "warp":
                contacts, rows = self.warp_sizes
                self._d0[key] = mjx.make_data(self.engine.model, impl="warp", naconmax=width * contacts, njmax=rows)
            else:
                self._d0[key] = mjx.make_data(self.engine.model)
        return self._d0[key]

    def _rollout_one(self, mx, d0, qpos0, ctrl0, key, plan, schedule):
        layout, config = self.engine.layout, self.engine.config
        hand_qpos = jp.asarray(layout.hand_qpos)
        # the state a grasp that has ended keeps; the rest of Data is derived from it by the next
        # step (MJX-Warp shares contact arrays across worlds, so Data itself is never merged)
        state_fields = ("qpos", "qvel", "act", "ctrl", "qacc_warmstart", "time")

        def substep(d, _):
            return mjx.step(mx, d), None

        def tick(carry, t):
            d, target, before, bad, over, ticks = carry
            wrist, spread, target = policy.tick_controls(config, key, plan, schedule, t, target)
            ctrl = d.ctrl.at[layout.wrist_ctrl].set(wrist).at[layout.finger_ctrl].set(target)
            ctrl = ctrl.at[layout.spread_ctrl].set(spread)
            stepped, _ = jax.lax.scan(substep, d.replace(ctrl=ctrl), None, length=config.substeps)
            active = (t < schedule.t_end) & ~bad & ~over
            bad = bad | (active & (_diverged(stepped) | _overflowed(stepped)))
            d = stepped.replace(**{f: jp.where(active, getattr(stepped, f), getattr(d, f)) for f in state_fields})
            ticks = ticks + active
            before = jp.where(active & (t == schedule.t_close_end - 1), d.qpos[hand_qpos], before)
            decided = policy.outcome_decided(config, schedule.t_close_end, t + 1,
                                             *clearance(layout, self.engine.model, stepped.geom_xpos[:, 2],
                                                       stepped.geom_xmat.reshape(-1, 9), stepped.qvel))
            over = over | (active & decided)
            return (d, target, before, bad, over, ticks), None

        d = d0.replace(qpos=qpos0, ctrl=ctrl0)
        init = (d, jp.full(3, config.preshape_rad, d.qpos.dtype), jp.zeros(len(layout.hand_qpos), d.qpos.dtype),
                jp.asarray(False), jp.asarray(False), jp.asarray(0))
        (d, target, before, bad, _, ticks), _ = jax.lax.scan(tick, init, jp.arange(self.n_ticks))
        return (d.qpos, d.qvel, d.ctrl), target, before, bad, ticks

    def _width(self, batch_size: int, n: int) -> int:
        n_dev = len(jax.devices())
        return -(-min(batch_size, n) // n_dev) * n_dev  # a multiple of the device count

    def _batch_args(self, planned, idx: np.ndarray) -> tuple:
        """The rollout's inputs for the grasps at idx (indices into the planned arrays), after the model."""
        keys, plan, schedule = planned
        d0 = self.d0(len(idx))
        states = [self.engine.initial_state(int(g), plan, schedule) for g in idx]
        qpos0 = jp.asarray(np.stack([s[0] for s in states]), d0.qpos.dtype)
        ctrl0 = jp.asarray(np.stack([s[1] for s in states]), d0.ctrl.dtype)
        args = (qpos0, ctrl0, jp.asarray(keys[idx]), policy.GraspPlan(**{f: v[idx] for f, v in plan.items()}),
                policy.Schedule(**{f: v[idx] for f, v in schedule.items()}))
        return (d0, *(jax.device_put(args, self.sharding) if self.sharding is not None else args))

    def compile_seconds(self, planned, batch_size: int) -> float:
        """Traces and compiles (or loads from the persistent cache) the rollout for this batch; runs nothing."""
        width = self._width(batch_size, len(planned[0]))
        args = self._batch_args(planned, np.zeros(width, np.int64))
        start = time.perf_counter()
        self._rollout.lower(self.mx, *args).compile()
        return time.perf_counter() - start

    def run(self, planned, batch_size: int, on_done=None) -> list[dict]:
        """Runs the planned grasps (engine.plan's keys, plan, schedule); one record each, in order."""
        engine = self.engine
        model, layout, config = engine.model, engine.layout, engine.config
        keys, plan, schedule = planned
        n = len(keys)
        width = self._width(batch_size, n)
        records = []
        data = mujoco.MjData(model)
        for start in range(0, n, width):
            real = np.arange(start, min(start + width, n))
            idx = np.concatenate([real, np.full(width - len(real), real[-1])])  # pad: one compiled shape
            args = self._batch_args(planned, idx)
            final, target, before, bad, ticks = self._rollout(self.mx, *args)
            target = np.asarray(target, np.float64)
            qpos, qvel, ctrl = (np.asarray(a, np.float64) for a in final)
            before, bad, ticks = np.asarray(before, np.float64), np.asarray(bad), np.asarray(ticks)
            for i in range(len(real)):
                g = real[i]
                record = engine.empty_outcome()  # what a diverged grasp keeps
                record.update(diverged=bool(bad[i]), joint_angles=before[i], n_ticks=int(ticks[i]),
                              finger_target_final=target[i])
                if not bad[i]:
                    data.qpos[:], data.qvel[:], data.ctrl[:] = qpos[i], qvel[i], ctrl[i]
                    mujoco.mj_forward(model, data)
                    record.update(evaluate(model, data, layout, config, engine.pile_outside[plan["pile"][g]]))
                records.append(record)
                if on_done is not None:
                    on_done(record, None if bad[i] else data)
        return records
