"""Where shards run: what a shard source provides, the engine spec a shard runs on, and this process's source.

A shard is consecutive grasp ids of one stream; its rows depend only on the seed and
the ids, so any source (this process, mogx.collect.ray_shards on a cluster) gives the
same data set.
"""

import dataclasses
import itertools
import os
from typing import Hashable, Protocol

import numpy as np

from mogx.models.scene import SceneConfig
from mogx.rollout.config import GraspConfig
from mogx.rollout.engine import MJX_BACKENDS, GraspEngine, resolve_backend

MAX_ENGINES = 32  # engines a process keeps: one for each stream of an interleaved run (the paper's 22)


@dataclasses.dataclass(frozen=True)
class EngineSpec:
    """What a shard runs on: hashable, so that a process keeps the engine it built."""
    scene: SceneConfig  # the stream's (mogx.runspec.Stream)
    grasp: GraspConfig
    seed: int
    backend: str
    batch: int
    nthread: int  # mujoco.batch threads; 0: all cores


class ShardSource(Protocol):
    """What the scheduling loop (mogx.collect.schedule) needs from a place that runs shards."""

    backend: str  # resolved: native, mjx or mjx-warp
    device: str  # in words, for the data set's attributes
    batch: int  # grasps an engine simulates at once
    chunk: int  # grasp ids a shard
    nthread: int
    window: int  # shards in flight at most

    def submit(self, spec: EngineSpec, ids: np.ndarray) -> Hashable:
        """Starts a shard; returns its handle."""

    def next_done(self, handles: list) -> tuple[Hashable, dict]:
        """Waits for one of the handles' shards: (its handle, its rows); ShardFailed if it cannot be run."""

    def cancel(self, handle) -> None:
        """Drops a shard whose rows are no longer needed."""

    def close(self) -> None:
        ...


def run_shard(engines: dict, spec: EngineSpec, ids: np.ndarray) -> dict:
    """The rows of one shard of grasp ids, on the engine of spec; `engines` keeps the MAX_ENGINES used last."""
    engine = engines.pop(spec, None)
    if engine is None:
        engine = GraspEngine(spec.scene, spec.grasp, seed=spec.seed, backend=spec.backend, batch_size=spec.batch,
                             nthread=spec.nthread)
    engines[spec] = engine  # the most recent last
    while len(engines) > MAX_ENGINES:
        del engines[next(iter(engines))]
    return engine.run(ids)


class LocalShards:
    """Runs the shards in this process, one at a time in submission order, a shard a batch (all cores on native)."""

    window = 1  # shards in flight: one, so a --successes run simulates nothing past its goal

    def __init__(self, backend: str, batch: int):
        import jax

        self.backend, self.batch, self.chunk, self.nthread = resolve_backend(backend), batch, batch, 0
        self.device = str(jax.devices()[0]) if self.backend in MJX_BACKENDS else f"cpu x{os.cpu_count()} (mujoco.batch)"
        self._engines, self._queue, self._handles = {}, {}, itertools.count()

    def submit(self, spec: EngineSpec, ids: np.ndarray) -> int:
        handle = next(self._handles)
        self._queue[handle] = (spec, ids)
        return handle

    def next_done(self, handles) -> tuple[int, dict]:
        handle = min(handles)  # the oldest
        return handle, run_shard(self._engines, *self._queue.pop(handle))

    def cancel(self, handle: int) -> None:
        self._queue.pop(handle, None)

    def close(self) -> None:
        pass
