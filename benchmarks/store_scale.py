"""The store at scale: what a commit costs at 100, 1,000 and 5,000 parts, and reading a large data set.

    python benchmarks/store_scale.py --parts 100,1000,5000 --adds 200
    python benchmarks/store_scale.py --read-rows 100000 --read-parts 2000

Commit: DIR is given N parts of 64 grasps at 50 objects (copies of one part file,
listed in the run state), then `--adds` more parts arrive back to back, as fast as a
driver can take them. Reported: one full commit at N (index rewrite and run state
save: what every part cost before commits were batched), one part file written, and
the mean Store.add (what a part costs now, the batched commits included).

Read: mogx.dataset.open on ROWS rows over PARTS parts of 11 kinds, filter by kind,
and read the successes' columns (every field of the rows where success is true).
"""

import argparse
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

from _common import positive_int, positive_ints, save
from mogx.collect import store as store_module
from mogx.collect.run import RunConfig
from mogx.models.objects import BASIC_SHAPES
from mogx.models.scene import scene_xml
from mogx.rollout import record
from mogx.rollout.config import GraspConfig

GRASPS_A_PART, N_OBJECTS = 64, 50


def _fill(out: Path, run: RunConfig, counts: list[tuple[int, int]], successes_every: int = 10) -> None:
    """Writes parts of (stream, rows) by copying one file per stream and row count, and a run state listing them."""
    (out / "parts").mkdir(parents=True)
    maker = store_module.Store.__new__(store_module.Store)  # only for its file naming and writer
    maker.out, maker.run = out, run
    templates, parts, next_first = {}, [], {}
    for stream, n in counts:
        first = next_first.get(stream, run.resolved[stream].base)
        next_first[stream] = first + n
        rows = record.blank_columns(n, N_OBJECTS, record.NAMES)
        rows["grasp_id"] = first + np.arange(n)
        rows["success"] = rows["grasp_id"] % successes_every == 0
        kind, size = run.streams[stream]
        rows["object"], rows["size"] = np.full(n, kind.encode(), "S24"), np.full(n, size.encode(), "S8")
        part = store_module.Part(stream, first, n, int(rows["success"].sum()))
        if (stream, n) not in templates:
            maker._write(part, rows)
            templates[stream, n] = maker._path(part)
        else:  # the same bytes under the part's name: only the index's and the reader's costs matter here
            shutil.copyfile(templates[stream, n], maker._path(part))
        parts.append(part)
    store_module.RunState(out).save(parts)


def _attrs(run: RunConfig) -> dict:
    return store_module.data_set_attrs(run, "native", "benchmark")


def _models(run: RunConfig) -> dict:
    return {stream.name: scene_xml(stream.scene) for stream in run.resolved}


def commit_cost(n_parts: int, adds: int) -> dict:
    run = RunConfig(streams=(("sphere", "large"),), attempts=9_000_000, successes=None, max_attempts=None,
                    n_objects=N_OBJECTS, seed=0, grasp=GraspConfig())
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        _fill(out, run, [(0, GRASPS_A_PART)] * n_parts)
        store = store_module.Store(out, run, _attrs(run), _models(run))
        start = time.perf_counter()
        store._pending = True
        store.commit()  # what each part cost before: the whole index rewritten, the state saved
        full_commit = time.perf_counter() - start
        rows = record.blank_columns(GRASPS_A_PART, N_OBJECTS)
        first = run.resolved[0].base + n_parts * GRASPS_A_PART
        part = store_module.Part(0, first, GRASPS_A_PART, 0)
        start = time.perf_counter()
        store._write(part, {**rows, "grasp_id": first + np.arange(GRASPS_A_PART)})
        part_write = time.perf_counter() - start
        store._path(part).unlink()
        commits, start = store.state.step, time.perf_counter()
        for k in range(adds):
            rows["grasp_id"] = first + (k * GRASPS_A_PART) + np.arange(GRASPS_A_PART)
            store.add(0, rows)
        per_add = (time.perf_counter() - start) / adds
        commits = store.state.step - commits
        store.close()
    return {"parts": n_parts, "full_commit_s": full_commit, "part_write_s": part_write, "add_s": per_add,
            "commits_in_adds": commits, "adds": adds}


def read_cost(n_rows: int, n_parts: int) -> dict:
    kinds = list(BASIC_SHAPES)
    run = RunConfig(streams=tuple((k, "large") for k in kinds), attempts=9_000_000, successes=None,
                    max_attempts=None, n_objects=N_OBJECTS, seed=0, grasp=GraspConfig())
    per_part = n_rows // n_parts
    counts = [(p % len(kinds), per_part) for p in range(n_parts)]
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        _fill(out, run, counts)
        start = time.perf_counter()
        store_module.Store(out, run, _attrs(run), _models(run))  # writes the index
        index_s = time.perf_counter() - start
        import mogx.dataset

        start = time.perf_counter()
        with mogx.dataset.open(out) as ds:
            opened = time.perf_counter()
            rows = ds.select(object="cone")
            selected = time.perf_counter()
            wanted = rows[ds.read("success", rows)]
            columns = {f: ds.read(f, wanted) for f in ds.fields}
            read = time.perf_counter()
            total = len(ds)
        return {"rows": total, "parts": n_parts, "index_write_s": index_s,
                "open_s": opened - start, "select_kind_s": selected - opened, "read_successes_s": read - selected,
                "successes_read": len(wanted), "fields": len(columns)}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--parts", type=positive_ints, default=[100, 1000, 5000])
    p.add_argument("--adds", type=positive_int, default=200)
    p.add_argument("--read-rows", type=positive_int, default=100_000)
    p.add_argument("--read-parts", type=positive_int, default=2000)
    p.add_argument("--skip-read", action="store_true")
    args = p.parse_args()
    result = {"commit": []}
    for n in args.parts:
        row = commit_cost(n, args.adds)
        print(f"{n:6d} parts: full commit {row['full_commit_s']:.3f} s, part file {row['part_write_s'] * 1e3:.1f} ms, "
              f"Store.add {row['add_s'] * 1e3:.1f} ms ({row['commits_in_adds']} commits in {args.adds} adds)",
              flush=True)
        result["commit"].append(row)
    if not args.skip_read:
        result["read"] = read_cost(args.read_rows, args.read_parts)
        print(result["read"])
    save("store_scale", result)


if __name__ == "__main__":
    main()
