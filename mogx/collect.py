"""`python -m mogx.collect`: grasp data sets in HDF5, crash-safe and resumable.

Presets:
  demo      sphere, large, 256 attempts: a small real data set in a few minutes (default)
  paper     the 11 basic shapes x 2 sizes, until 26,200 successes in total (1,191 each)
            (a kind and size gives up after --max-attempts, default 100 x successes)
  everyday  the 8 everyday objects, until 100 successes each (the paper's rule)

The grasp ids of each kind and size run in shards: one per --batch here, or
--shard ids per Ray task with --ray ADDRESS (docs/cluster.md); the data set is
the same either way, since a grasp's key depends only on the seed and its id.

Layout of DIR: parts/*.h5 (immutable, one per shard, named by its grasp ids,
renamed into place when complete), grasps.h5 (virtual datasets over the parts,
rewritten atomically), state/ (orbax-checkpoint run state: the parts committed),
run.json (the config). Run the same command again to resume; a different config
on the same DIR is refused unless --overwrite.
"""

import argparse
import dataclasses
import hashlib
import itertools
import json
import os
import shutil
import sys
import time
from pathlib import Path

import h5py
import numpy as np

from mogx import __version__
from mogx.dataset import FILE_NAME, SCHEMA_VERSION
from mogx.models.objects import BASIC_SHAPES, EVERYDAY_OBJECTS, OBJECT_KINDS, check_size, sizes_of
from mogx.models.scene import N_OBJECTS_RANGE, SceneConfig, compile_scene, scene_xml
from mogx.rollout.config import GraspConfig
from mogx.rollout.engine import BACKENDS, MJX_BACKENDS, GraspEngine, resolve_backend

PRESETS = {
    "demo": dict(objects=["sphere"], sizes=["large"], attempts=256, successes=None),
    "paper": dict(objects=list(BASIC_SHAPES), sizes=["small", "large"], attempts=None, successes=1191),
    "everyday": dict(objects=list(EVERYDAY_OBJECTS), sizes=["real"], attempts=None, successes=100),
}
STREAMS = [(k, s) for k in OBJECT_KINDS for s in sizes_of(k)]  # a global index for grasp ids
IDS_PER_STREAM = 10_000_000
LAYOUT = 2  # of DIR: parts named by their grasp ids, listed in the run state (1: one per batch, in order)
DEFAULT_SHARD = 64


class UsageError(Exception):
    """Bad input: reported with exit status 2 before any work."""


class ShardFailed(RuntimeError):
    """A shard could not be run (a Ray task failed past its retries): the run stops, resumable."""


@dataclasses.dataclass(frozen=True)
class RunConfig:
    streams: tuple  # ((kind, size), ...) in collection order
    attempts: int | None
    successes: int | None
    max_attempts: int | None  # with successes: give a kind and size up after this many attempts
    n_objects: int
    seed: int
    grasp: GraspConfig

    def as_json(self) -> dict:
        d = dataclasses.asdict(self)
        d["grasp"] = json.loads(self.grasp.to_json())
        return d

    def digest(self) -> str:
        return hashlib.sha256(json.dumps(self.as_json(), sort_keys=True).encode()).hexdigest()[:16]


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m mogx.collect", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--preset", default="demo", help=f"one of: {', '.join(PRESETS)} (default demo)")
    p.add_argument("--objects", help=f"comma-separated kinds: {', '.join(OBJECT_KINDS)}")
    p.add_argument("--sizes", help="comma-separated sizes: small, large (basic shapes), real (everyday)")
    goal = p.add_mutually_exclusive_group()
    goal.add_argument("--successes", type=int, help="per kind and size, attempt until N successes")
    goal.add_argument("--attempts", type=int, help="per kind and size, exactly N attempts")
    p.add_argument("--max-attempts", type=int,
                   help="with --successes: stop a kind and size after N attempts (default 100 x successes)")
    p.add_argument("--n-objects", type=int, default=SceneConfig.n_objects,
                   help=f"objects per bin {N_OBJECTS_RANGE} (default {SceneConfig.n_objects})")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--backend", default="auto", help=f"one of: {', '.join(BACKENDS)}")
    p.add_argument("--batch", type=int, default=64, help="grasps simulated at once (default 64)")
    p.add_argument("--ray", metavar="ADDRESS",
                   help="run the shards as tasks on a Ray cluster: local (start Ray on this machine), "
                        "auto (join the running cluster) or HOST:PORT (docs/cluster.md)")
    p.add_argument("--shard", type=int,
                   help=f"with --ray: grasp ids per Ray task, each its own part file (default {DEFAULT_SHARD})")
    p.add_argument("--out", help="output directory (default runs/PRESET)")
    p.add_argument("--overwrite", action="store_true", help="replace a data set of a different config in --out")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    return p


def _run_config(args) -> RunConfig:
    if args.preset not in PRESETS:
        raise UsageError(f"unknown preset {args.preset!r}; valid presets: {', '.join(PRESETS)}")
    preset = PRESETS[args.preset]
    objects = args.objects.split(",") if args.objects else preset["objects"]
    sizes = args.sizes.split(",") if args.sizes else None
    streams = []
    for kind in objects:
        # a preset's sizes apply to the kinds that have them; --sizes applies to every kind
        for size in sizes or [s for s in preset["sizes"] if s in sizes_of(kind)] or sizes_of(kind):
            check_size(kind, size)  # also rejects an unknown kind, naming the valid ones
            streams.append((kind, size))
    for name in ("successes", "attempts", "max_attempts", "batch", "n_objects", "shard"):
        value = getattr(args, name)
        if value is not None and value <= 0:
            raise UsageError(f"--{name.replace('_', '-')} must be a positive integer, got {value}")
    if args.seed < 0:
        raise UsageError(f"--seed must be a non-negative integer, got {args.seed}")
    if args.shard is not None and args.ray is None:
        raise UsageError(f"--shard {args.shard} applies only with --ray; without it a part is one --batch")
    lo, hi = N_OBJECTS_RANGE
    if not lo <= args.n_objects <= hi:
        raise UsageError(f"--n-objects must be in [{lo}, {hi}], got {args.n_objects}")
    attempts, successes = args.attempts, args.successes
    if attempts is None and successes is None:
        attempts, successes = preset["attempts"], preset["successes"]
    if max(attempts or 0, successes or 0) >= IDS_PER_STREAM:
        raise UsageError(f"at most {IDS_PER_STREAM - 1} attempts or successes per kind and size")
    resolve_backend(args.backend)
    if args.max_attempts is not None and successes is None:
        raise UsageError("--max-attempts applies to a run until N successes (--successes, or the paper and everyday "
                         "presets); with --attempts the count is exact")
    if args.max_attempts is not None and args.max_attempts >= IDS_PER_STREAM:
        raise UsageError(f"--max-attempts must be below {IDS_PER_STREAM}, got {args.max_attempts}")
    max_attempts = None
    if successes is not None:
        max_attempts = min(args.max_attempts or 100 * successes, IDS_PER_STREAM - 1)
    return RunConfig(streams=tuple(dict.fromkeys(streams)), attempts=attempts, successes=successes,
                     max_attempts=max_attempts, n_objects=args.n_objects, seed=args.seed, grasp=GraspConfig())


def _check_memory(run: RunConfig, batch: int) -> None:
    """Refuses a batch whose MjData (one per slot: a persistent mujoco.batch) cannot fit."""
    kind, size = run.streams[0]
    model = compile_scene(SceneConfig(kind, size, run.n_objects, timestep_s=run.grasp.timestep_s))
    need = batch * (model.narena + model.nbuffer)
    available = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_AVPHYS_PAGES")
    if need > 0.8 * available:
        raise UsageError(f"--batch {batch} needs about {need / 2**30:.1f} GiB, more than this machine has free "
                         f"({available / 2**30:.1f} GiB); use a smaller --batch")


def _prepare_dir(out: Path, config: RunConfig, overwrite: bool, backend: str = "native") -> None:
    """Makes DIR ready for `config` on `backend` (resolved: native, mjx or mjx-warp), refusing another run's DIR."""
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / f".probe{os.getpid()}"
        probe.write_text("ok")
        probe.unlink()
    except OSError as error:
        raise UsageError(f"cannot write to --out {out}: {error.strerror}") from None
    run_file = out / "run.json"
    if run_file.exists():
        try:
            old = json.loads(run_file.read_text())
            old_config = old["config"]
        except (ValueError, KeyError, TypeError):
            old = old_config = None
        if old is None:
            refusal = f"{run_file} is not a mogx run file"
        elif old.get("digest") != config.digest() or old.get("layout") != LAYOUT:
            new = json.loads(json.dumps(config.as_json()))
            diff = [k for k in sorted(set(old_config) | set(new)) if old_config.get(k) != new.get(k)]
            what = f"another config (differs in: {', '.join(diff)})" if diff else "an older mogx (layout 1)"
            refusal = f"{out} holds a data set of {what}"
        elif old.get("backend", backend) != backend:  # the backends do not give identical rows
            refusal = (f"{out} was collected on the {old['backend']} backend and this run would use {backend} "
                       f"(pass --backend {old['backend']} to resume)")
        elif any((out / "parts").glob("*.h5")) and not (out / "state").is_dir():
            # the run state lists the parts a resume keeps: without it every part would be dropped
            refusal = f"{out} has parts but no run state ({out / 'state'}); restore it"
        else:
            refusal = None
        if refusal is not None:
            if not overwrite:
                raise UsageError(f"{refusal}; use --overwrite to replace it, or another --out")
            for name in ("parts", "state", FILE_NAME, "run.json"):
                path = out / name
                shutil.rmtree(path) if path.is_dir() else path.unlink(missing_ok=True)
    if not run_file.exists():
        _atomic_write_text(run_file, json.dumps({"digest": config.digest(), "layout": LAYOUT, "backend": backend,
                                                 "config": config.as_json()}, indent=1))


def _atomic_write_text(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + f".tmp{os.getpid()}")
    tmp.write_text(text)
    os.replace(tmp, path)


# --- the data set on disk: parts, index, run state -----------------------------------------------
@dataclasses.dataclass(frozen=True)
class Part:
    """One part file: a shard's consecutive grasp ids of one stream (kind and size)."""
    stream: int  # index into RunConfig.streams
    first: int  # grasp id of its first row
    count: int
    successes: int


class RunState:
    """The committed parts, rows of (stream, first, count, successes); saved with orbax."""

    def __init__(self, out: Path):
        import orbax.checkpoint as ocp

        self._ocp = ocp
        self.manager = ocp.CheckpointManager(out.resolve() / "state", options=ocp.CheckpointManagerOptions(max_to_keep=2))
        self.step = self.manager.latest_step() or 0
        self.parts = np.zeros((0, 4), np.int64)
        if self.step:
            self.parts = np.asarray(self.manager.restore(self.step, args=ocp.args.StandardRestore())["parts"])

    def save(self, parts: list[Part]) -> None:
        # never empty (orbax refuses zero-size arrays): a save follows a new part, and a cut keeps the goal's part
        self.step += 1
        rows = np.array([[p.stream, p.first, p.count, p.successes] for p in parts], np.int64)
        self.manager.save(self.step, args=self._ocp.args.StandardSave({"parts": rows}))
        self.manager.wait_until_finished()


class Store:
    """DIR's parts, index and run state: the one writer of all three, for local and Ray runs alike.

    Shards may finish in any order. The run state is the commit point: a part file
    it does not list was written after the last save, and is removed on open (its
    grasps run again, identically). Once a stream's parts from its first id on
    reach the goal, what lies past it (speculative shards of a --successes run) is cut.
    """

    def __init__(self, out: Path, run: RunConfig, attrs: dict):
        self.out, self.run, self.attrs, self.models = out, run, attrs, {}
        (out / "parts").mkdir(exist_ok=True)
        self.state = RunState(out)
        self.parts: list[list[Part]] = [[] for _ in run.streams]
        for row in sorted(self.state.parts.tolist(), key=lambda row: row[1]):  # by first id
            part = Part(*row)
            if self._path(part).exists():  # one deleted by hand is run again
                self.parts[part.stream].append(part)
        listed = {self._path(p).name for stream in self.parts for p in stream}
        for path in (out / "parts").iterdir():
            if path.name not in listed:  # written after the last save, or a temp file
                path.unlink()
        self._length: dict[int, int] = {}  # attempts of each finished stream
        for i, parts in enumerate(self.parts):
            self._commit(i, parts)  # finishes a cut that a crash interrupted
        self.write_index()

    def _path(self, part: Part) -> Path:
        kind, size = self.run.streams[part.stream]
        return self.out / "parts" / f"{kind}_{size}_{part.first:010d}-{part.first + part.count - 1:010d}.h5"

    def attempts(self, i: int) -> int:
        return sum(p.count for p in self.parts[i])

    def successes(self, i: int) -> int:
        return sum(p.successes for p in self.parts[i])

    def finished(self, i: int) -> bool:
        return i in self._length

    def missing(self, i: int) -> list[tuple[int, int]]:
        """The [start, stop) grasp id ranges of stream i that no part holds, up to its attempt limit."""
        if self.finished(i):
            return []
        at = _stream_base(self.run.streams[i])
        limit = at + (self.run.attempts or self.run.max_attempts)
        gaps = []
        for p in self.parts[i]:
            if p.first > at:
                gaps.append((at, p.first))
            at = p.first + p.count
        return gaps + [(at, limit)] if at < limit else gaps

    def add(self, i: int, rows: dict) -> None:
        """Commits a finished shard of stream i: its rows become a part file."""
        kind, size = self.run.streams[i]
        n = len(rows["grasp_id"])
        rows = {**rows, "object": np.full(n, kind.encode(), "S24"), "size": np.full(n, size.encode(), "S8")}
        part = Part(i, int(rows["grasp_id"][0]), n, int(np.sum(rows["success"])))
        self._write(part, rows)
        self._commit(i, self.parts[i] + [part])

    def _commit(self, i: int, parts: list[Part]) -> None:
        """Makes `parts`, cut at the goal, stream i's parts: index and state first, then old files go."""
        kept = self._cut(i, sorted(parts, key=lambda p: p.first))
        if kept == self.parts[i]:
            return
        written = set(self.parts[i]) | set(parts)
        self.parts[i] = kept
        self.write_index()
        self.state.save([p for stream in self.parts for p in stream])
        for part in written - set(kept):
            self._path(part).unlink(missing_ok=True)

    def _cut(self, i: int, parts: list[Part]) -> list[Part]:
        """The parts without what lies past the stream's goal, once its parts from the start reach it."""
        length = self._final_length(i, parts)
        if length is None:
            return parts
        self._length[i] = length
        end = _stream_base(self.run.streams[i]) + length
        kept = []
        for p in parts:
            if p.first + p.count > end > p.first:
                kept.append(self._truncated(p, end - p.first))
            elif p.first < end:
                kept.append(p)
        return kept

    def _final_length(self, i: int, parts: list[Part]) -> int | None:
        """Attempts of stream i as a single process would make them, or None while a shard it needs is missing."""
        run, base = self.run, _stream_base(self.run.streams[i])
        at, successes = base, 0
        for p in parts:
            if p.first != at:
                return None  # a gap: an earlier shard is still running
            if run.successes is not None and successes + p.successes >= run.successes:
                with h5py.File(self._path(p), "r") as f:
                    hits = np.flatnonzero(f["success"][()])
                return p.first - base + int(hits[run.successes - successes - 1]) + 1  # the N-th success
            at, successes = at + p.count, successes + p.successes
        limit = run.attempts or run.max_attempts
        return limit if at - base >= limit else None

    def _truncated(self, part: Part, n: int) -> Part:
        """A copy of the part's first n rows, as a new immutable file."""
        with h5py.File(self._path(part), "r") as f:
            rows = {field: f[field][:n] for field in f}
        cut = Part(part.stream, part.first, n, int(rows["success"].sum()))
        self._write(cut, rows)
        return cut

    def _write(self, part: Part, rows: dict) -> None:
        path = self._path(part)
        tmp = path.with_name(path.name + f".tmp{os.getpid()}")
        with h5py.File(tmp, "w") as f:
            for field, values in rows.items():
                f.create_dataset(field, data=np.asarray(values), chunks=True, compression="gzip", compression_opts=4)
        os.replace(tmp, path)

    def write_index(self) -> None:
        parts = [p for stream in self.parts for p in stream]
        for i in sorted({p.stream for p in parts}):
            kind, size = self.run.streams[i]
            if f"{kind}_{size}" not in self.models:
                self.models[f"{kind}_{size}"] = scene_xml(SceneConfig(kind, size, self.run.n_objects,
                                                                        timestep_s=self.run.grasp.timestep_s))
        _write_index(self.out, [(self._path(p), p.count) for p in parts], self.attrs, self.models)


def _stream_base(stream: tuple[str, str]) -> int:
    return STREAMS.index(stream) * IDS_PER_STREAM


def _write_index(out: Path, parts: list[tuple[Path, int]], attrs: dict, models: dict) -> None:
    """grasps.h5: one virtual dataset per field over the (path, rows) parts, written to a temp name and renamed."""
    tmp = out / f"{FILE_NAME}.tmp{os.getpid()}"
    with h5py.File(tmp, "w", libver="latest") as f:
        for key, value in attrs.items():
            f.attrs[key] = value
        group = f.create_group("models")
        for name, xml in models.items():
            group.create_dataset(name, data=np.bytes_(xml))
        if parts:
            with h5py.File(parts[0][0], "r") as first:
                shapes = {k: (first[k].shape[1:], first[k].dtype) for k in first}
            total = sum(n for _, n in parts)
            for field, (shape, dtype) in shapes.items():
                layout = h5py.VirtualLayout(shape=(total,) + shape, dtype=dtype)
                at = 0
                for p, n in parts:
                    layout[at: at + n] = h5py.VirtualSource(os.path.relpath(p, out), field, shape=(n,) + shape)
                    at += n
                f.create_virtual_dataset(field, layout, fillvalue=None)
        else:
            f.create_dataset("grasp_id", data=np.zeros(0, np.int64))
    os.replace(tmp, out / FILE_NAME)


def _attrs(run: RunConfig, backend: str, device: str) -> dict:
    import jax
    import mujoco

    try:
        from importlib.metadata import version
        mjx_version = version("mujoco-mjx")
    except Exception:  # pragma: no cover
        mjx_version = "unknown"
    return {"schema_version": SCHEMA_VERSION, "config": json.dumps(run.as_json(), sort_keys=True),
            "seed": run.seed, "mogx_version": __version__, "mujoco_version": mujoco.__version__,
            "mujoco_mjx_version": mjx_version, "jax_version": jax.__version__, "backend": backend,
            "device": device, "created": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}


# --- running shards -----------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class EngineSpec:
    """What a shard runs on: hashable, so that a process keeps the engine it built."""
    kind: str
    size: str
    n_objects: int
    grasp: GraspConfig
    seed: int
    backend: str
    batch: int
    nthread: int  # mujoco.batch threads; 0: all cores


def run_shard(engines: dict, spec: EngineSpec, ids: np.ndarray) -> dict:
    """The rows of one shard of grasp ids, on the engine of spec; `engines` keeps the two built last."""
    engine = engines.pop(spec, None)
    if engine is None:
        engine = GraspEngine(SceneConfig(spec.kind, spec.size, spec.n_objects), spec.grasp, seed=spec.seed,
                             backend=spec.backend, batch_size=spec.batch, nthread=spec.nthread)
    engines[spec] = engine  # the most recent last; two cover a worker that finishes one stream and starts the next
    while len(engines) > 2:
        del engines[next(iter(engines))]
    return engine.run(ids)


class LocalShards:
    """Runs the shards in this process, one at a time in id order, a shard a batch (all cores on native)."""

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


class Progress:
    def __init__(self, quiet: bool, total: int | None, label: str, already_done: int):
        self.quiet, self.label, self.start, self.last_print = quiet, label, time.time(), 0.0
        self.already_done = self.shown = already_done  # attempts of an earlier run: not in this run's rate
        self.bar = None
        if not quiet and sys.stderr.isatty():
            from tqdm import tqdm

            self.bar = tqdm(total=total, initial=already_done, desc=label, unit="grasp", file=sys.stderr)

    def update(self, attempts: int, successes: int, remaining_attempts: float | None) -> None:
        """remaining_attempts: attempts still to go (estimated from the success rate for --successes)."""
        if self.quiet:
            return
        rate = (attempts - self.already_done) / max(time.time() - self.start, 1e-9)
        info = f"successes {successes} ({successes / max(attempts, 1):.1%}) {rate:.2f} grasps/s"
        if remaining_attempts is not None:
            info += f" ETA {remaining_attempts / max(rate, 1e-9):.0f}s"
        if self.bar is not None:
            self.bar.update(attempts - self.shown)
            self.bar.set_postfix_str(info)
        elif time.time() - self.last_print > 5:
            print(f"{self.label}: attempts {attempts} {info}", file=sys.stderr, flush=True)
            self.last_print = time.time()
        self.shown = attempts

    def close(self):
        if self.bar is not None:
            self.bar.close()


def _remaining(run: RunConfig, store: Store, i: int) -> float | None:
    if store.finished(i):
        return 0
    attempts, successes = store.attempts(i), store.successes(i)
    if run.attempts is not None:
        return run.attempts - attempts
    if successes:  # attempts per success so far, times the successes to go
        return (run.successes - successes) * attempts / successes
    return None


def _shards_to_run(store: Store, chunk: int):
    """(stream, grasp ids) of the shards still to run, in stream and id order, none once a stream is finished."""
    for i in range(len(store.run.streams)):
        for start, stop in store.missing(i):
            for first in range(start, stop, chunk):
                if store.finished(i):
                    break
                yield i, np.arange(first, min(first + chunk, stop), dtype=np.int64)


def collect(run: RunConfig, out: Path, backend: str, batch: int, quiet: bool, shards=None) -> None:
    """Runs what DIR still lacks; shards: where they run (LocalShards by default, or mogx.distributed.RayShards)."""
    shards = shards or LocalShards(backend, batch)
    store = Store(out, run, _attrs(run, shards.backend, shards.device))  # DIR opens as a data set from here on
    specs = [EngineSpec(kind, size, run.n_objects, run.grasp, run.seed, shards.backend, shards.batch, shards.nthread)
             for kind, size in run.streams]
    todo, running, progress = _shards_to_run(store, shards.chunk), {}, {}
    while True:
        # keep the window full; for --successes the shards past the goal are speculative
        while len(running) < shards.window and (shard := next(todo, None)) is not None:
            i, ids = shard
            if i not in progress:
                kind, size = run.streams[i]
                progress[i] = Progress(quiet, run.attempts, f"{kind} {size}", store.attempts(i))
            running[shards.submit(specs[i], ids)] = i
        if not running:
            break
        handle, rows = shards.next_done(list(running))
        i = running.pop(handle)
        if store.finished(i):
            continue  # past the goal of a --successes stream: surplus
        store.add(i, rows)
        progress[i].update(store.attempts(i), store.successes(i), _remaining(run, store, i))
        if store.finished(i):
            for handle in [h for h, stream in running.items() if stream == i]:
                shards.cancel(handle)
                del running[handle]
            progress[i].close()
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


def _shards(args, batch: int):
    """Where the shards run: this process, or the Ray cluster of --ray (joined here: a bad address is bad input)."""
    if args.ray is None:
        return LocalShards(args.backend, batch)
    from mogx import distributed

    return distributed.RayShards(args.ray, args.backend, batch, args.shard or DEFAULT_SHARD, args.quiet)


def main(argv=None) -> int:
    parser = _parser()
    args = parser.parse_args(argv)
    shards = None
    try:
        try:
            run = _run_config(args)
            # a Ray task simulates at most its shard at once, and several tasks share a machine
            batch = args.batch if args.ray is None else min(args.batch, args.shard or DEFAULT_SHARD)
            _check_memory(run, batch)
            out = Path(args.out or f"runs/{args.preset}")
            shards = _shards(args, batch)  # first: a bad --ray must not cost an --overwrite its data set
            _prepare_dir(out, run, args.overwrite, shards.backend)
        except (UsageError, ValueError) as error:
            parser.error(str(error))  # exit status 2, before any work
        try:
            collect(run, out, args.backend, args.batch, args.quiet, shards)
        except (OSError, ShardFailed) as error:  # a full disk, a vanished directory: what is written stays readable
            print(f"mogx.collect: stopped: {error}; the data set holds every part written before it, "
                  f"run the same command again to resume", file=sys.stderr)
            return 1
    finally:
        if shards is not None:
            shards.close()
    return 0


if __name__ == "__main__":
    # run as the module mogx.collect, not as __main__: mogx.distributed imports it, and the errors it raises
    # and the shard specs Ray pickles must be its classes
    from mogx.collect import main as module_main

    sys.exit(module_main())
