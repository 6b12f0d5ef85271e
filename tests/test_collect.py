"""python -m mogx.collect end to end: data set, SIGKILL and resume, batch invariance, bad input."""

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import mogx.dataset
from mogx.collect import command, schedule, shards, store
from mogx.collect.run import RunConfig
from mogx.errors import UsageError
from mogx.rollout import record
from mogx.rollout.config import GraspConfig

# a tiny, quick config: 10 spheres, short closing
TINY = ["--objects", "sphere", "--sizes", "large", "--n-objects", "10", "--seed", "3", "--quiet"]


def _collect(*args, check=True):
    result = subprocess.run([sys.executable, "-m", "mogx.collect", *TINY, *args], capture_output=True, text=True,
                            env={**os.environ, "JAX_PLATFORMS": "cpu"})
    if check:
        assert result.returncode == 0, result.stderr
    return result


def _rows(path) -> dict:
    with mogx.dataset.open(path) as ds:
        return {f: ds[f] for f in ds.fields}


def _assert_same_rows(a: dict, b: dict):
    assert sorted(a) == sorted(b)
    for field in a:
        np.testing.assert_array_equal(a[field], b[field], err_msg=field)


def test_end_to_end_data_set_is_consistent(reference):
    with mogx.dataset.open(reference) as ds:
        assert len(ds) == 12
        ids = ds["grasp_id"]
        assert len(np.unique(ids)) == len(ids)
        success, held = ds["success"], ds["held_count"]
        assert (held[success] >= 2).all() and (held[~success] < 2).all()
        assert (ds["held_mask"].sum(axis=1) == held).all()
        assert ds["joint_angles"].shape == (12, 8) and ds["tactile"].shape == (12, 96)
        assert set(ds["object"]) == {"sphere"} and set(ds["size"]) == {"large"}
        assert len(ds.select(object="sphere", size="large")) == 12 and len(ds.select(object="cone")) == 0
        assert ds.row(0)["object"] == "sphere"
        assert ds.attrs["schema_version"] == record.SCHEMA_VERSION and ds.config["n_objects"] == 10
        assert "<mujoco" in ds.model_xml("sphere", "large")
        for name in ("mujoco_version", "jax_version", "mogx_version", "backend", "device", "created"):
            assert name in ds.attrs


def test_other_batch_gives_identical_rows(reference, tmp_path):
    _collect("--attempts", "12", "--batch", "5", "--out", str(tmp_path))
    _assert_same_rows(_rows(reference), _rows(tmp_path))


def test_sigkill_then_resume_gives_identical_rows(reference, tmp_path):
    cmd = [sys.executable, "-m", "mogx.collect", *TINY, "--attempts", "12", "--batch", "4", "--out", str(tmp_path)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 300
    while time.time() < deadline and not list(tmp_path.glob("parts/*.h5")):
        time.sleep(0.05)  # kill it once the first batch is flushed, in the middle of the second
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    with mogx.dataset.open(tmp_path) as ds:  # what was flushed opens
        assert len(ds) < 12
    _collect("--attempts", "12", "--batch", "4", "--out", str(tmp_path))
    _assert_same_rows(_rows(reference), _rows(tmp_path))


def test_successes_goal_stops_at_the_nth_success(tmp_path, monkeypatch):
    """With a stand-in engine whose successes are known, the run stops at the 3rd, for any batch."""
    class FakeEngine:
        def __init__(self, *args, **kwargs):
            pass

        def run(self, ids):
            ids = np.asarray(ids)
            success = ids % 5 == 2  # ids ...2, ...7, ...12 succeed
            rows = record.blank_columns(len(ids), n_objects=10)
            rows.update(grasp_id=ids, success=success, held_count=np.where(success, 2, 0))
            return rows

    monkeypatch.setattr(shards, "GraspEngine", FakeEngine)
    monkeypatch.setattr(schedule, "scene_xml", lambda *a: "<mujoco/>")
    for batch in (4, 7):
        run = RunConfig(streams=(("sphere", "large"),), attempts=None, successes=3, max_attempts=300,
                        n_objects=10, seed=0, grasp=GraspConfig())
        out = tmp_path / f"b{batch}"
        store.prepare_dir(out, run, overwrite=False)
        schedule.collect(run, out, "native", batch, quiet=True)
        with mogx.dataset.open(out) as ds:
            assert ds["success"].sum() == 3 and ds["success"][-1] and len(ds) == 13
    # a kind that never succeeds stops at max_attempts instead of running forever
    run = RunConfig(streams=(("sphere", "large"),), attempts=None, successes=30, max_attempts=20,
                    n_objects=10, seed=0, grasp=GraspConfig())
    store.prepare_dir(tmp_path / "cap", run, overwrite=False)
    schedule.collect(run, tmp_path / "cap", "native", 7, quiet=True)
    with mogx.dataset.open(tmp_path / "cap") as ds:
        assert len(ds) == 20 and ds["success"].sum() == 4


@pytest.mark.parametrize("args,message", [
    (["--preset", "huge"], "valid presets: demo, paper, everyday"),
    (["--objects", "pyramid"], "valid kinds: sphere"),
    (["--sizes", "medium"], "valid sizes: small, large"),
    (["--backend", "cuda"], "valid backends: auto, native, mjx"),
    (["--attempts", "0"], "--attempts must be a positive integer"),
    (["--successes", "-3"], "--successes must be a positive integer"),
    (["--batch", "100000000"], "use a smaller --batch"),
    (["--seed", "-1"], "--seed must be a non-negative integer"),
    (["--successes", "3", "--max-attempts", "0"], "--max-attempts must be a positive integer"),
    (["--attempts", "3", "--max-attempts", "2"], "--max-attempts applies to a run until N successes"),
    (["--successes", "3", "--max-attempts", "99999999"], "--max-attempts must be below 10000000, got 99999999"),
])
def test_bad_input_exits_2_with_a_message(args, message, tmp_path):
    result = _collect(*args, "--out", str(tmp_path / "x"), check=False)
    assert result.returncode == 2 and message in result.stderr
    assert not (tmp_path / "x" / "grasps.h5").exists()


def test_mjx_warp_without_its_package_exits_2_before_writing_anything(monkeypatch, tmp_path, capsys):
    monkeypatch.setitem(sys.modules, "warp", None)  # as on a machine without the warp extra
    with pytest.raises(SystemExit) as stop:
        command.main([*TINY, "--backend", "mjx-warp", "--out", str(tmp_path / "x")])
    error = capsys.readouterr().err
    assert stop.value.code == 2 and "pip install 'mogx[warp]'" in error and "auto, native, mjx" in error
    assert not (tmp_path / "x").exists()


def test_streams_of_mixed_kinds_take_each_kinds_own_sizes():
    args = command._parser().parse_args(["--objects", "sphere,coin", "--attempts", "3"])
    assert command._run_config(args).streams == (("sphere", "large"), ("coin", "real"))
    args = command._parser().parse_args(["--preset", "everyday", "--objects", "coin,cone"])
    assert command._run_config(args).streams == (("coin", "real"), ("cone", "small"), ("cone", "large"))
    args = command._parser().parse_args(["--objects", "coin", "--sizes", "small"])
    with pytest.raises(ValueError, match="valid sizes: real"):
        command._run_config(args)


def test_other_config_on_existing_dir_is_refused_and_untouched(reference, tmp_path):
    import shutil

    copy = tmp_path / "copy"
    shutil.copytree(reference, copy, symlinks=True)
    before = _rows(copy)
    result = _collect("--attempts", "12", "--batch", "4", "--out", str(copy), "--seed", "4", check=False)
    assert result.returncode == 2 and "differs in: seed" in result.stderr
    _assert_same_rows(before, _rows(copy))


def test_parts_without_their_run_state_or_a_broken_run_file_are_refused_and_untouched(reference, tmp_path):
    import shutil

    for name, damage in (("no_state", lambda d: shutil.rmtree(d / "state")),
                         ("bad_run_file", lambda d: (d / "run.json").write_text("{not json"))):
        copy = tmp_path / name
        shutil.copytree(reference, copy, symlinks=True)
        damage(copy)
        before = sorted(p.name for p in (copy / "parts").iterdir())
        result = _collect("--attempts", "12", "--batch", "4", "--out", str(copy), check=False)
        assert result.returncode == 2 and "use --overwrite" in result.stderr, result.stderr
        assert ("no run state" if name == "no_state" else "not a mogx run file") in result.stderr
        assert sorted(p.name for p in (copy / "parts").iterdir()) == before


def test_resuming_on_another_backend_is_refused(reference, tmp_path):
    import shutil

    copy = tmp_path / "copy"
    shutil.copytree(reference, copy, symlinks=True)
    run = command._run_config(command._parser().parse_args([*TINY, "--attempts", "12", "--batch", "4"]))
    with pytest.raises(UsageError, match="collected on the native backend and this run would use mjx"):
        store.prepare_dir(copy, run, overwrite=False, backend="mjx")
    store.prepare_dir(copy, run, overwrite=False, backend="native")  # the same backend resumes


def test_resuming_after_a_change_of_the_scene_defaults_is_refused(reference, tmp_path, monkeypatch):
    """The same command line, but mogx's large spheres became 40 mm: the rows would not be one data set."""
    import shutil

    from mogx.models import objects

    copy = tmp_path / "copy"
    shutil.copytree(reference, copy, symlinks=True)
    run = command._run_config(command._parser().parse_args([*TINY, "--attempts", "12", "--batch", "4"]))
    store.prepare_dir(copy, run, overwrite=False, backend="native")  # unchanged: it resumes
    monkeypatch.setitem(objects.BASIC_SIZES_M, "large", 0.04)  # a later mogx, whose spheres are larger
    run = command._run_config(command._parser().parse_args([*TINY, "--attempts", "12", "--batch", "4"]))
    with pytest.raises(UsageError, match="differs in: scenes"):
        store.prepare_dir(copy, run, overwrite=False, backend="native")


def test_unwritable_out_exits_2(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    result = _collect("--attempts", "2", "--out", str(blocker / "sub"), check=False)
    assert result.returncode == 2 and "cannot write to --out" in result.stderr


def test_dataset_open_refuses_foreign_files(tmp_path):
    import h5py

    with h5py.File(tmp_path / "other.h5", "w") as f:
        f["x"] = 1
    with pytest.raises(ValueError, match="not a mogx data set"):
        mogx.dataset.open(tmp_path / "other.h5")
    with h5py.File(tmp_path / "future.h5", "w") as f:
        f.attrs["schema_version"] = 99
    with pytest.raises(ValueError, match="schema version 99"):
        mogx.dataset.open(tmp_path / "future.h5")
    with pytest.raises(FileNotFoundError):
        mogx.dataset.open(tmp_path / "none")


def test_a_full_disk_stops_with_a_message_and_keeps_what_was_written(reference, tmp_path, monkeypatch, capsys):
    import errno

    write, calls = store.Store._write, []

    def write_until_the_disk_fills(store, part, rows):
        calls.append(part)
        if len(calls) == 2:  # the second part: a half-written temp file, then ENOSPC
            path = store._path(part)
            path.with_name(path.name + f".tmp{os.getpid()}").write_bytes(b"\0" * 100)
            raise OSError(errno.ENOSPC, "No space left on device")
        write(store, part, rows)

    monkeypatch.setattr(store.Store, "_write", write_until_the_disk_fills)
    monkeypatch.setenv("JAX_PLATFORMS", "cpu")
    args = [*TINY, "--attempts", "12", "--batch", "4", "--out", str(tmp_path)]
    assert command.main(args) == 1
    assert "No space left on device" in capsys.readouterr().err
    with mogx.dataset.open(tmp_path) as ds:  # the first part is there, whole
        assert len(ds) == 4
    monkeypatch.setattr(store.Store, "_write", write)  # space again: the same command resumes
    assert command.main(args) == 0
    _assert_same_rows(_rows(reference), _rows(tmp_path))
    assert not list(tmp_path.glob("parts/*.tmp*"))


# --- --set NAME=VALUE ---------------------------------------------------------------------------
NARROW = ["--set", "spread_range_rad=0,0.5", "--set", "depth_range_m=0.06,0.07"]


def test_settings_are_recorded_and_give_the_rows_of_an_engine_with_them(tmp_path):
    import json

    from mogx.runspec import stream_base
    from mogx.models.scene import SceneConfig
    from mogx.rollout.engine import GraspEngine
    from mogx.rollout.settings import apply_settings

    _collect(*NARROW, "--attempts", "4", "--batch", "2", "--out", str(tmp_path))
    settings = {"spread_range_rad": [0, 0.5], "depth_range_m": [0.06, 0.07]}
    assert json.loads((tmp_path / "run.json").read_text())["config"]["settings"] == settings
    rows = _rows(tmp_path)
    with mogx.dataset.open(tmp_path) as ds:
        assert ds.config["settings"] == settings and ds.config["grasp"]["spread_range_rad"] == [0, 0.5]
    assert (rows["spread_rad"] <= 0.5).all()
    grasp, scene = apply_settings(GraspConfig(), SceneConfig("sphere", "large", n_objects=10),
                                  {"spread_range_rad": (0, 0.5), "depth_range_m": (0.06, 0.07)})
    engine = GraspEngine(scene, grasp, seed=3, backend="native")
    expected = engine.run(stream_base("sphere", "large") + np.arange(4))
    _assert_same_rows({**expected, "object": rows["object"], "size": rows["size"]}, rows)
    # a changed setting on the same DIR is refused, naming what differs, and nothing is touched
    result = _collect("--set", "spread_range_rad=0,0.6", "--attempts", "4", "--out", str(tmp_path), check=False)
    assert result.returncode == 2 and "differs in: grasp, settings" in result.stderr
    _assert_same_rows(rows, _rows(tmp_path))


@pytest.mark.parametrize("setting,message", [
    ("spread=1", "unknown setting 'spread'; valid settings: timestep_s"),
    ("n_objects=many", "setting n_objects='many': expected an integer"),
    ("spread_range_rad=1,0", "GraspConfig.spread_range_rad must be an interval"),
    ("size_m", "must be NAME=VALUE"),
])
def test_a_bad_setting_exits_2_before_writing_anything(setting, message, tmp_path):
    result = _collect("--set", setting, "--attempts", "2", "--out", str(tmp_path / "x"), check=False)
    assert result.returncode == 2 and message in result.stderr, result.stderr
    assert not (tmp_path / "x").exists()


def test_n_objects_is_the_setting_n_objects():
    parse = lambda *a: command._run_config(command._parser().parse_args(["--attempts", "2", *a]))
    by_flag, by_setting = parse("--n-objects", "12"), parse("--set", "n_objects=12")
    assert by_flag == by_setting and by_flag.n_objects == 12 and by_flag.digest == by_setting.digest
    assert by_flag.resolved[0].scene.n_objects == 12
    assert parse("--n-objects", "12", "--set", "n_objects=12") == by_flag
    with pytest.raises(ValueError, match="n_objects given twice, as 12 and 20"):  # neither silently wins
        parse("--n-objects", "12", "--set", "n_objects=20")


def test_dataset_summary_counts_every_attempt_once_per_kind_and_size(reference):
    """`python -m mogx.dataset DIR`: per kind and size the attempts, successes (two or more held, the paper's
    rule) and held-count histogram of the grasps themselves; a missing DIR exits 2 naming it."""
    with mogx.dataset.open(reference) as ds:
        rows = mogx.dataset.summary(ds)
        held, success = ds["held_count"], ds["success"]
    assert sum(r["attempts"] for r in rows) == len(held) == 12
    assert sum(r["successes"] for r in rows) == int(success.sum()) == int((held >= 2).sum())
    assert [sum(r["held_hist"]) for r in rows] == [r["attempts"] for r in rows]
    assert sum(r["held_hist"][0] + r["held_hist"][1] for r in rows) == int((held < 2).sum())
    printed = subprocess.run([sys.executable, "-m", "mogx.dataset", str(reference)], capture_output=True, text=True)
    assert printed.returncode == 0 and f"12 attempts, {int(success.sum())} successes" in printed.stdout
    missing = subprocess.run([sys.executable, "-m", "mogx.dataset", str(reference / "nope")], capture_output=True, text=True)
    assert missing.returncode == 2 and "no mogx data set" in missing.stderr
