"""`python -m mogx.collect`: grasp data sets in HDF5, crash-safe and resumable.

Presets:
  demo      sphere, large, 256 attempts: a small real data set in a few minutes (default)
  paper     the 11 basic shapes x 2 sizes, until 26,200 successes in total (1,191 each)
            (a kind and size gives up after --max-attempts, default 100 x successes)
  everyday  the 8 everyday objects, until 100 successes each (the paper's rule)

Layout of DIR: parts/*.h5 (immutable, one per batch, renamed into place when
complete), grasps.h5 (virtual datasets over the parts, rewritten atomically),
state/ (orbax-checkpoint run state), run.json (the config). Run the same
command again to resume; a different config on the same DIR is refused unless
--overwrite.
"""

import argparse
import dataclasses
import hashlib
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
from mogx.models.scene import N_OBJECTS_RANGE, SceneConfig, build_spec, compile_scene
from mogx.rollout.config import GraspConfig
from mogx.rollout.engine import BACKENDS, GraspEngine, resolve_backend

PRESETS = {
    "demo": dict(objects=["sphere"], sizes=["large"], attempts=256, successes=None),
    "paper": dict(objects=list(BASIC_SHAPES), sizes=["small", "large"], attempts=None, successes=1191),
    "everyday": dict(objects=list(EVERYDAY_OBJECTS), sizes=["real"], attempts=None, successes=100),
}
STREAMS = [(k, s) for k in OBJECT_KINDS for s in sizes_of(k)]  # a global index for grasp ids
IDS_PER_STREAM = 10_000_000
STRING_FIELDS = ("object", "size")


class UsageError(Exception):
    """Bad input: reported with exit status 2 before any work."""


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
    p.add_argument("--n-objects", type=int, default=40, help=f"objects per bin {N_OBJECTS_RANGE} (default 40)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--backend", default="auto", help=f"one of: {', '.join(BACKENDS)}")
    p.add_argument("--batch", type=int, default=64, help="grasps simulated at once (default 64)")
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
    for name in ("successes", "attempts", "max_attempts", "batch", "n_objects"):
        value = getattr(args, name)
        if value is not None and value <= 0:
            raise UsageError(f"--{name.replace('_', '-')} must be a positive integer, got {value}")
    if args.seed < 0:
        raise UsageError(f"--seed must be a non-negative integer, got {args.seed}")
    lo, hi = N_OBJECTS_RANGE
    if not lo <= args.n_objects <= hi:
        raise UsageError(f"--n-objects must be in [{lo}, {hi}], got {args.n_objects}")
    attempts, successes = args.attempts, args.successes
    if attempts is None and successes is None:
        attempts, successes = preset["attempts"], preset["successes"]
    if max(attempts or 0, successes or 0) >= IDS_PER_STREAM:
        raise UsageError(f"at most {IDS_PER_STREAM - 1} attempts or successes per kind and size")
    resolve_backend(args.backend)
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


def _prepare_dir(out: Path, config: RunConfig, overwrite: bool) -> None:
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / f".probe{os.getpid()}"
        probe.write_text("ok")
        probe.unlink()
    except OSError as error:
        raise UsageError(f"cannot write to --out {out}: {error.strerror}") from None
    run_file = out / "run.json"
    if run_file.exists():
        old = json.loads(run_file.read_text())
        if old.get("digest") != config.digest():
            if not overwrite:
                new = json.loads(json.dumps(config.as_json()))
                diff = [k for k in sorted(set(old["config"]) | set(new)) if old["config"].get(k) != new.get(k)]
                raise UsageError(f"{out} holds a data set of another config (differs in: {', '.join(diff)}); "
                                 f"use --overwrite to replace it or another --out")
            for name in ("parts", "state", FILE_NAME, "run.json"):
                path = out / name
                shutil.rmtree(path) if path.is_dir() else path.unlink(missing_ok=True)
    if not run_file.exists():
        _atomic_write_text(run_file, json.dumps({"digest": config.digest(), "config": config.as_json()}, indent=1))


def _atomic_write_text(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + f".tmp{os.getpid()}")
    tmp.write_text(text)
    os.replace(tmp, path)


# --- run state (orbax) ------------------------------------------------------------------------
class RunState:
    """Per stream: attempts done and successes; saved with orbax after every part."""

    def __init__(self, out: Path, n_streams: int):
        import orbax.checkpoint as ocp

        self._ocp = ocp
        self.manager = ocp.CheckpointManager(out.resolve() / "state", options=ocp.CheckpointManagerOptions(max_to_keep=2))
        self.step = self.manager.latest_step()
        if self.step is None:
            self.attempts, self.successes, self.step = np.zeros(n_streams, np.int64), np.zeros(n_streams, np.int64), 0
        else:
            state = self.manager.restore(self.step, args=ocp.args.StandardRestore())
            self.attempts, self.successes = np.asarray(state["attempts"]), np.asarray(state["successes"])

    def save(self) -> None:
        self.step += 1
        self.manager.save(self.step, args=self._ocp.args.StandardSave(
            {"attempts": self.attempts.copy(), "successes": self.successes.copy()}))
        self.manager.wait_until_finished()


# --- writing ------------------------------------------------------------------------------------
def _write_part(out: Path, kind: str, size: str, rows: dict) -> Path:
    parts = out / "parts"
    parts.mkdir(exist_ok=True)
    first = int(rows["grasp_id"][0])
    path = parts / f"{kind}_{size}_{first:010d}.h5"
    tmp = path.with_name(path.name + f".tmp{os.getpid()}")
    with h5py.File(tmp, "w") as f:
        for field, values in rows.items():
            values = np.asarray(values)
            f.create_dataset(field, data=values, chunks=True, compression="gzip", compression_opts=4)
    os.replace(tmp, path)
    return path


def _parts(out: Path, run: RunConfig, attempts: np.ndarray) -> list[Path]:
    """The parts the run state covers, in stream and id order; stray ones are removed."""
    keep = []
    for path in sorted((out / "parts").glob("*.h5")) if (out / "parts").exists() else []:
        stem, first = path.stem.rsplit("_", 1)
        stream = next((i for i, (k, s) in enumerate(run.streams) if f"{k}_{s}" == stem), None)
        if stream is None or int(first) - _stream_base(run.streams[stream]) >= attempts[stream]:
            path.unlink()  # written after the last saved state: it will be written again, identically
        else:
            keep.append((stream, int(first), path))
    for tmp in (out / "parts").glob("*.tmp*") if (out / "parts").exists() else []:
        tmp.unlink()
    return [p for _, _, p in sorted(keep)]


def _stream_base(stream: tuple[str, str]) -> int:
    return STREAMS.index(stream) * IDS_PER_STREAM


def _write_index(out: Path, parts: list[Path], attrs: dict, models: dict) -> None:
    """grasps.h5: one virtual dataset per field over all parts, written to a temp name and renamed."""
    tmp = out / f"{FILE_NAME}.tmp{os.getpid()}"
    with h5py.File(tmp, "w", libver="latest") as f:
        for key, value in attrs.items():
            f.attrs[key] = value
        group = f.create_group("models")
        for name, xml in models.items():
            group.create_dataset(name, data=np.bytes_(xml))
        if parts:
            with h5py.File(parts[0], "r") as first:
                shapes = {k: (first[k].shape[1:], first[k].dtype) for k in first}
            lengths = []
            for p in parts:
                with h5py.File(p, "r") as part:
                    lengths.append(part["grasp_id"].shape[0])
            total = sum(lengths)
            for field, (shape, dtype) in shapes.items():
                layout = h5py.VirtualLayout(shape=(total,) + shape, dtype=dtype)
                at = 0
                for p, n in zip(parts, lengths):
                    layout[at: at + n] = h5py.VirtualSource(os.path.relpath(p, out), field, shape=(n,) + shape)
                    at += n
                f.create_virtual_dataset(field, layout, fillvalue=None)
        else:
            f.create_dataset("grasp_id", data=np.zeros(0, np.int64))
    os.replace(tmp, out / FILE_NAME)


def _attrs(run: RunConfig, backend: str) -> dict:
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
            "device": str(jax.devices()[0]) if backend == "mjx" else f"cpu x{os.cpu_count()} (mujoco.batch)",
            "created": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}


# --- the loop -------------------------------------------------------------------------------------
class Progress:
    def __init__(self, quiet: bool, total: int | None, label: str, already_done: int):
        self.quiet, self.label, self.start, self.last_print = quiet, label, time.time(), 0.0
        self.already_done = already_done  # attempts of an earlier run: not in this run's rate
        self.bar = None
        if not quiet and sys.stderr.isatty():
            from tqdm import tqdm

            self.bar = tqdm(total=total, initial=already_done, desc=label, unit="grasp", file=sys.stderr)

    def update(self, attempts: int, successes: int, new: int, remaining_attempts: float | None) -> None:
        """remaining_attempts: attempts still to go (estimated from the success rate for --successes)."""
        if self.quiet:
            return
        rate = (attempts - self.already_done) / max(time.time() - self.start, 1e-9)
        info = f"successes {successes} ({successes / max(attempts, 1):.1%}) {rate:.2f} grasps/s"
        if remaining_attempts is not None:
            info += f" ETA {remaining_attempts / max(rate, 1e-9):.0f}s"
        if self.bar is not None:
            self.bar.update(new)
            self.bar.set_postfix_str(info)
        elif time.time() - self.last_print > 5:
            print(f"{self.label}: attempts {attempts} {info}", file=sys.stderr, flush=True)
            self.last_print = time.time()

    def close(self):
        if self.bar is not None:
            self.bar.close()


def collect(run: RunConfig, out: Path, backend: str, batch: int, quiet: bool) -> None:
    streams = run.streams
    state = RunState(out, len(streams))
    parts = _parts(out, run, state.attempts)
    backend = resolve_backend(backend)
    attrs, models = _attrs(run, backend), {}
    goal = run.attempts if run.attempts is not None else run.successes
    _write_index(out, parts, attrs, models)  # from the first moment on, DIR opens as a data set
    for i, (kind, size) in enumerate(streams):
        models[f"{kind}_{size}"] = _model_xml(kind, size, run)
        if run.attempts is not None:
            done = lambda: state.attempts[i] >= run.attempts
        else:  # a kind the routine cannot pick from must not run forever
            done = lambda: state.successes[i] >= run.successes or state.attempts[i] >= run.max_attempts
        if done():  # finished before a resume
            continue
        engine = GraspEngine(SceneConfig(kind, size, run.n_objects), run.grasp, seed=run.seed, backend=backend,
                             batch_size=batch)
        progress = Progress(quiet, run.attempts, f"{kind} {size}", int(state.attempts[i]))
        while not done():
            n = min(batch, (run.attempts or run.max_attempts) - state.attempts[i])
            ids = _stream_base((kind, size)) + state.attempts[i] + np.arange(n)
            rows = engine.run(ids)
            if run.successes is not None:  # stop exactly at the N-th success, whatever the batch
                cum = state.successes[i] + np.cumsum(rows["success"])
                if cum[-1] >= run.successes:
                    rows = {k: v[: int(np.argmax(cum >= run.successes)) + 1] for k, v in rows.items()}
            count = len(rows["grasp_id"])
            rows["object"] = np.full(count, kind.encode(), "S24")
            rows["size"] = np.full(count, size.encode(), "S8")
            parts.append(_write_part(out, kind, size, rows))
            _write_index(out, parts, attrs, models)
            state.attempts[i] += count
            state.successes[i] += int(rows["success"].sum())
            state.save()
            if run.attempts is not None:
                remaining = run.attempts - state.attempts[i]
            elif state.successes[i]:  # attempts per success so far, times the successes to go
                remaining = (run.successes - state.successes[i]) * state.attempts[i] / state.successes[i]
            else:
                remaining = None
            progress.update(int(state.attempts[i]), int(state.successes[i]), count, remaining)
        progress.close()
    _write_index(out, parts, attrs, models)
    if not quiet:
        print(f"\n{'object':20s} {'size':6s} {'attempts':>8s} {'successes':>9s} {'rate':>6s}")
        for i, (kind, size) in enumerate(streams):
            a, s = int(state.attempts[i]), int(state.successes[i])
            short = run.successes is not None and s < run.successes
            print(f"{kind:20s} {size:6s} {a:8d} {s:9d} {s / max(a, 1):6.1%}"
                  + ("  (gave up at --max-attempts)" if short else ""))
        print(f"data set: {out / FILE_NAME} (goal per kind and size: {goal} "
              f"{'attempts' if run.attempts is not None else 'successes'})")


def _model_xml(kind: str, size: str, run: RunConfig) -> str:
    spec = build_spec(SceneConfig(kind, size, run.n_objects, timestep_s=run.grasp.timestep_s))
    spec.compile()
    return spec.to_xml()


def main(argv=None) -> int:
    parser = _parser()
    args = parser.parse_args(argv)
    try:
        run = _run_config(args)
        _check_memory(run, args.batch)
        out = Path(args.out or f"runs/{args.preset}")
        _prepare_dir(out, run, args.overwrite)
    except (UsageError, ValueError) as error:
        parser.error(str(error))  # exit status 2, before any work
    try:
        collect(run, out, args.backend, args.batch, args.quiet)
    except OSError as error:  # a full disk, a vanished directory: what is written stays readable
        print(f"mogx.collect: stopped: {error}; the data set holds every batch written before it, "
              f"run the same command again to resume", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
