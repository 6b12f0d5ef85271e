"""The scheduling loop: every stream of a run advanced together, a shard of each in turn, into the store.

Rows depend only on the seed and the grasp ids, and the store orders them by stream and
id, so the data set is the same whatever the order the shards run or finish in.
"""

from pathlib import Path

import numpy as np

from mogx.collect.progress import Progress
from mogx.collect.run import RunConfig
from mogx.collect.shards import EngineSpec, LocalShards, ShardSource
from mogx.collect.store import Store, data_set_attrs
from mogx.dataset import FILE_NAME
from mogx.models.scene import scene_xml
from mogx.rollout.engine import backend_scene


def interleaved_shards(store: Store, chunk: int):
    """(stream, grasp ids) of the shards still to run: a shard of each unfinished stream in turn (round robin),
    so that a partial run holds its share of every kind and size; none of a stream once it is finished."""
    def shards_of(i):
        for start, stop in store.missing(i):
            for first in range(start, stop, chunk):
                yield np.arange(first, min(first + chunk, stop), dtype=np.int64)

    pending = {i: shards_of(i) for i in range(len(store.run.streams))}
    while pending:
        for i in list(pending):
            ids = None if store.finished(i) else next(pending[i], None)
            if ids is None:
                del pending[i]
            else:
                yield i, ids


def collect(run: RunConfig, out: Path, backend: str, batch: int, quiet: bool, shards: ShardSource | None = None):
    """Runs what DIR still lacks; shards: where they run (LocalShards by default, or ray_shards.RayShards)."""
    shards = shards or LocalShards(backend, batch)
    # the model each stream's grasps run on, as the data set records it
    models = {s.name: scene_xml(backend_scene(s.scene, shards.backend)) for s in run.resolved}
    store = Store(out, run, data_set_attrs(run, shards.backend, shards.device), models)  # DIR opens as a data set
    specs = [EngineSpec(s.scene, s.grasp, run.seed, shards.backend, shards.batch, shards.nthread)
             for s in run.resolved]
    todo, running = interleaved_shards(store, shards.chunk), {}
    progress = Progress(run, store, quiet)
    try:
        while True:
            # keep the window full; for --successes the shards past the goal are speculative
            while len(running) < shards.window and (shard := next(todo, None)) is not None:
                i, ids = shard
                running[shards.submit(specs[i], ids)] = i
            if not running:
                break
            handle, rows = shards.next_done(list(running))
            i = running.pop(handle)
            if store.finished(i):
                continue  # past the goal of a --successes stream: surplus
            store.add(i, rows)
            progress.update()
            if store.finished(i):
                for handle in [h for h, stream in running.items() if stream == i]:
                    shards.cancel(handle)
                    del running[handle]
    finally:
        store.close()  # commits the parts written since the last commit
        progress.close()
    _summary(run, store, quiet)


def _summary(run: RunConfig, store: Store, quiet: bool) -> None:
    if quiet:
        return
    goal = run.attempts if run.attempts is not None else run.successes
    print(f"\n{'object':20s} {'size':6s} {'attempts':>8s} {'successes':>9s} {'rate':>6s}")
    for i, (kind, size) in enumerate(run.streams):
        a, s = store.attempts(i), store.successes(i)
        short = run.successes is not None and s < run.successes
        print(f"{kind:20s} {size:6s} {a:8d} {s:9d} {s / max(a, 1):6.1%}"
              + ("  (gave up at --max-attempts)" if short else ""))
    print(f"data set: {store.out / FILE_NAME} (goal per kind and size: {goal} "
          f"{'attempts' if run.attempts is not None else 'successes'})")
