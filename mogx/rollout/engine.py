"""GraspEngine: one scene, one grasp config, one seed; grasps by id on a backend.

    engine = GraspEngine(SceneConfig("sphere", "large"), GraspConfig(), seed=0)
    results = engine.run(np.arange(256))        # dict of per-grasp arrays
    engine.replay(17)                           # grasp 17 again, on native

Every backend returns the same columns (the record, mogx/rollout/record.py); the engine knows no
files: collection writes them.
"""

import copy
import dataclasses
import functools
import importlib.util

import jax
import jax.numpy as jp
import numpy as np

from mogx.models.scene import SceneConfig, compile_scene, settled_piles
from mogx.rollout import policy, record
from mogx.rollout.config import GraspConfig
from mogx.rollout.scene_state import SceneLayout, initial_state, object_positions, outside_bin, pile_top_z

BACKENDS = ("auto", "native", "mjx", "mjx-warp")
MJX_BACKENDS = ("mjx", "mjx-warp")  # MJX's JAX implementation and its Warp implementation (mujoco_warp)


def resolve_backend(backend: str) -> str:
    """`auto` is mjx where JAX sees a GPU or TPU, native otherwise; `mjx-warp` is asked for by name,
    and refused up front where its package is missing."""
    if backend not in BACKENDS:
        raise ValueError(f"unknown backend {backend!r}; valid backends: {', '.join(BACKENDS)}")
    if backend == "mjx-warp" and importlib.util.find_spec("warp") is None:
        others = [b for b in BACKENDS if b != "mjx-warp"]
        raise ValueError(f"backend mjx-warp needs the warp-lang package: pip install 'mogx[warp]'; "
                         f"valid backends without it: {', '.join(others)}")
    if backend == "auto":
        return "mjx" if jax.default_backend() in ("gpu", "cuda", "rocm", "tpu") else "native"
    return backend


def backend_scene(scene: SceneConfig, backend: str) -> SceneConfig:
    """The scene as `backend` simulates it. MJX has no sleeping islands, so its scenes stay
    awake; on native, sleeping at 0.01 m/s changed no outcome that benchmarks/fidelity.py tests at
    the 5 % level, alone or with the other physics defaults (benchmarks/README.md, physics cost)."""
    return scene if backend == "native" else dataclasses.replace(scene, sleep_tolerance=None)


def pile_seeds(seed: int, n_piles: int) -> list[int]:
    return [seed * 10_000 + i for i in range(n_piles)]


class GraspEngine:
    def __init__(self, scene: SceneConfig, config: GraspConfig = GraspConfig(), seed: int = 0,
                 backend: str = "auto", batch_size: int = 64, nthread: int = 0):
        if not (isinstance(batch_size, int) and 1 <= batch_size <= 65536):
            raise ValueError(f"batch_size must be an integer in [1, 65536], got {batch_size!r}")
        self.backend = resolve_backend(backend)
        self.scene = backend_scene(dataclasses.replace(scene, timestep_s=config.timestep_s), self.backend)
        self.config, self.seed, self.batch_size, self.nthread = config, int(seed), batch_size, nthread
        if self.backend != "native" and scene.solver == "pgs":
            raise ValueError(f"solver 'pgs' runs on the native backend only; MJX solves with newton or cg "
                             f"(backend {self.backend!r})")
        self.model = compile_scene(self.scene)
        self.layout = SceneLayout.of(self.model, self.scene, config.preshape_rad)
        self.piles = settled_piles(self.model, self.scene, pile_seeds(self.seed, config.n_piles))
        self.pile_top = pile_top_z(self.layout, self.piles, scene.object().radius_m)
        # (n_piles, n): objects a pile starts with outside the bin, which no grasp threw out
        self.pile_outside = outside_bin(self.layout, object_positions(self.layout, self.piles))
        self._plan_fn = jax.jit(jax.vmap(self._plan_one, in_axes=(0, None)))
        self._controls_fn = jax.jit(jax.vmap(functools.partial(policy.tick_controls, config)))
        self._mjx = None

    # --- shared by the backends ------------------------------------------------------
    def _plan_one(self, key, pile_top):
        plan = policy.sample_plan(self.config, key)
        schedule = policy.make_schedule(self.config, plan, pile_top[plan.pile], self.layout.tip_below_wrist_m,
                                        self.layout.rim_z)
        return plan, schedule

    def plan(self, grasp_ids) -> tuple[np.ndarray, dict, dict]:
        """(keys, plan columns, schedule columns) of the grasps, as numpy."""
        keys = policy.grasp_keys(self.seed, np.asarray(grasp_ids))
        plan, schedule = self._plan_fn(keys, jp.asarray(self.pile_top))
        as_np = lambda nt: {f: np.asarray(v) for f, v in nt._asdict().items()}
        return np.asarray(keys), as_np(plan), as_np(schedule)

    def controls(self, keys, plan: dict, schedule: dict, tick, target):
        wrist, spread, target = self._controls_fn(
            keys, policy.GraspPlan(**plan), policy.Schedule(**schedule), jp.asarray(tick), jp.asarray(target))
        return np.asarray(wrist), np.asarray(spread), np.asarray(target)

    def initial_state(self, g: int, plan: dict, schedule: dict):
        row = {f: float(plan[f][g]) for f in ("x_m", "y_m", "yaw_rad", "spread_rad")}
        return initial_state(self.layout, self.model, self.piles[int(plan["pile"][g])], row,
                             float(schedule["hover_z"][g]), self.config.preshape_rad)

    def empty_outcome(self) -> dict:
        """The outcome of a grasp that diverged: every outcome field of the record blank."""
        return record.blank_outcome(self.layout.n_objects)

    # --- running ------------------------------------------------------------------------
    def run(self, grasp_ids, on_done=None) -> dict:
        """Runs the grasps and returns the record's columns (mogx/rollout/record.py), in the order given.

        on_done(record, data), if given, is called as each grasp ends, with its
        outcome and its final MjData (None if it diverged), valid only during the call.
        """
        grasp_ids = np.asarray(grasp_ids, dtype=np.int64)
        if grasp_ids.ndim != 1 or len(grasp_ids) == 0 or (grasp_ids < 0).any():
            raise ValueError("grasp_ids must be a non-empty 1-D array of non-negative integers")
        planned = self.plan(grasp_ids)
        if self.backend == "native":
            from mogx.rollout import native

            records = native.run(self, planned, self.batch_size, self.nthread, on_done)
        else:
            from mogx.rollout import mjx_backend

            if self._mjx is None:
                self._mjx = mjx_backend.MjxRunner(self, impl="warp" if self.backend == "mjx-warp" else "jax")
            records = self._mjx.run(planned, self.batch_size, on_done)
        keys, plan, schedule = planned
        outcome = {field: np.stack([np.asarray(r[field]) for r in records]) for field in records[0]}
        return record.columns(self.layout.n_objects, record.ENGINE_FIELDS,
                              {"grasp_id": grasp_ids, "key": keys.astype(np.uint32), **plan, **schedule, **outcome})

    def replay(self, grasp_id: int, with_data: bool = False):
        """Re-simulates one grasp alone on native and returns its row (and its final MjData).

        mujoco.batch is bit-identical to one MjData per simulation at any thread
        count, so this reproduces the grasp as any batch on native ran it.
        """
        engine = copy.copy(self)  # shares the compiled model and the piles
        engine.backend, engine.batch_size, engine.nthread, engine._mjx = "native", 1, 1, None
        final = []
        keep = lambda outcome, data: final.append(None if data is None else copy.copy(data))
        row = {k: v[0] for k, v in engine.run([grasp_id], on_done=keep).items()}
        return (row, final[0]) if with_data else row
