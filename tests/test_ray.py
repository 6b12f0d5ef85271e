"""Collection in shards: out of order and resumed (in process), and on a local Ray cluster of two CPUs:
the rows of a single process, a killed worker's shard run again, --successes cut at the N-th, no Ray installed."""

import importlib.util
import os
import secrets
import signal
import socket
import subprocess
import sys
import time

import numpy as np
import pytest

import mogx.dataset
from mogx.collect import command, schedule, shards, store
from mogx.collect.run import RunConfig
from mogx.rollout import record
from mogx.rollout.config import GraspConfig

from test_collect import TINY, _assert_same_rows, _collect, _rows  # its tiny config, run the same way

ENV = {**os.environ, "JAX_PLATFORMS": "cpu"}
needs_ray = pytest.mark.skipif(importlib.util.find_spec("ray") is None, reason="the ray extra: pip install 'mogx[ray]'")


# --- shards out of order, a driver that dies: in process, on a stand-in engine -------------------
def _stand_in_shard(engines, spec, ids):
    """A shard's rows without simulating: the grasps whose id ends in 2 or 7 succeed."""
    success = ids % 5 == 2
    rows = record.blank_columns(len(ids), n_objects=10)
    rows.update(grasp_id=ids, success=success, held_count=np.where(success, 2, 0))
    return rows


class Died(Exception):
    pass


class Scrambled(shards.LocalShards):
    """Several shards in flight, finished in a random order, as on a cluster; optionally dies after some."""

    window = 4

    def __init__(self, order_seed: int, chunk: int, die_after: int | None = None):
        super().__init__("native", batch=chunk)
        self.rng, self.die_after = np.random.default_rng(order_seed), die_after

    def next_done(self, handles):
        if self.die_after is not None:
            if self.die_after == 0:
                raise Died()
            self.die_after -= 1
        return super().next_done([handles[self.rng.integers(len(handles))]])


@pytest.fixture
def fake(monkeypatch):
    monkeypatch.setattr(shards, "run_shard", _stand_in_shard)
    monkeypatch.setattr(schedule, "scene_xml", lambda *a: "<mujoco/>")


def _run(tmp_path, name, goal: dict, source=None, batch=3):
    run = RunConfig(streams=(("sphere", "large"), ("cone", "small")), attempts=goal.get("attempts"),
                    successes=goal.get("successes"), max_attempts=goal.get("max_attempts"),
                    n_objects=10, seed=0, grasp=GraspConfig())
    out = tmp_path / name
    store.prepare_dir(out, run, overwrite=False)
    schedule.collect(run, out, "native", batch, quiet=True, shards=source)
    return out


@pytest.mark.parametrize("backend", ["native", "mjx"])
def test_a_data_set_stores_the_model_its_backend_ran(tmp_path, monkeypatch, backend):
    """MJX has no sleeping islands: an mjx run's data set holds the awake model it simulated."""
    import mujoco

    monkeypatch.setattr(shards, "run_shard", _stand_in_shard)
    run = RunConfig(streams=(("sphere", "large"),), attempts=3, successes=None, max_attempts=None, n_objects=10,
                    seed=0, grasp=GraspConfig())
    store.prepare_dir(tmp_path, run, overwrite=False, backend=backend)
    schedule.collect(run, tmp_path, backend, 3, quiet=True, shards=shards.LocalShards(backend, batch=3))
    with mogx.dataset.open(tmp_path) as ds:
        model = mujoco.MjModel.from_xml_string(ds.model_xml("sphere", "large"))
        assert ds.attrs["backend"] == backend
    asleep = bool(model.opt.enableflags & mujoco.mjtEnableBit.mjENBL_SLEEP)
    assert asleep == (backend == "native")  # the defaults sleep on native


def _rows_in_part_files(out) -> int:
    import h5py

    total = 0
    for path in (out / "parts").iterdir():
        with h5py.File(path, "r") as part:
            total += part["grasp_id"].shape[0]
    return total


# the stand-in's 2nd success is id 7: a --successes 2 stream ends inside a shard of 3 (6, 7, 8)
GOALS = [dict(attempts=7), dict(successes=2, max_attempts=300), dict(successes=30, max_attempts=9)]


@pytest.mark.parametrize("goal", GOALS, ids=["attempts", "successes", "max-attempts"])
def test_shards_out_of_order_give_the_in_order_rows(fake, tmp_path, goal):
    in_order = _rows(_run(tmp_path, "in_order", goal))
    for seed in range(2):
        out = _run(tmp_path, f"scrambled{seed}", goal, Scrambled(seed, chunk=3))
        _assert_same_rows(in_order, _rows(out))
        with mogx.dataset.open(out) as ds:
            ids = ds["grasp_id"]
        assert len(np.unique(ids)) == len(ids)
        assert _rows_in_part_files(out) == len(ids)  # nothing past a --successes goal is left on disk
    if goal.get("successes") == 2:
        assert len(in_order["grasp_id"]) == 2 * 8 and in_order["success"].sum() == 4


class Recording(shards.LocalShards):
    """This process's shards, with the stream of each submitted shard recorded."""

    def __init__(self, chunk: int):
        super().__init__("native", batch=chunk)
        self.submitted = []

    def submit(self, spec, ids):
        self.submitted.append((spec.scene.kind, len(ids)))
        return super().submit(spec, ids)


def test_streams_advance_together_and_a_finished_one_takes_no_more_attempts(fake, tmp_path, monkeypatch):
    """Spheres succeed at ids ending in 2 or 7, cones never: with --successes 2 the spheres stop after
    their 3rd shard of 3 (ids 0-8), while the cones go on to --max-attempts; until then they alternate."""
    def spheres_only(engines, spec, ids):
        rows = _stand_in_shard(engines, spec, ids)
        if spec.scene.kind == "cone":
            rows["success"][:], rows["held_count"][:] = False, 0
        return rows

    monkeypatch.setattr(shards, "run_shard", spheres_only)
    source = Recording(chunk=3)
    out = _run(tmp_path, "interleaved", dict(successes=2, max_attempts=12), source)
    kinds = [kind for kind, _ in source.submitted]
    assert kinds == ["sphere", "cone"] * 3 + ["cone"]
    with mogx.dataset.open(out) as ds:
        assert len(ds.select(object="sphere")) == 8 and len(ds.select(object="cone")) == 12


@pytest.mark.parametrize("goal", GOALS[:2], ids=["attempts", "successes"])
def test_driver_that_dies_resumes_to_the_same_rows(fake, tmp_path, goal):
    in_order = _rows(_run(tmp_path, "in_order", goal))
    for die_after in (2, 5):
        with pytest.raises(Died):
            _run(tmp_path, f"d{die_after}", goal, Scrambled(die_after, chunk=2, die_after=die_after))
        with mogx.dataset.open(tmp_path / f"d{die_after}") as ds:  # the shards finished so far are kept
            assert 0 < len(ds) <= die_after * 2
        out = _run(tmp_path, f"d{die_after}", goal, Scrambled(die_after + 1, chunk=3))  # another shard size
        _assert_same_rows(in_order, _rows(out))


def test_a_crash_before_a_save_resumes_to_the_same_rows(fake, tmp_path, monkeypatch):
    """The driver dies before the first save, or before the save that cuts a stream at its goal."""
    goal = dict(successes=2, max_attempts=300)
    in_order = _rows(_run(tmp_path, "in_order", goal))
    save = store.RunState.save
    # the cut leaves ids 6 and 7 of the shard 6, 7, 8: the first save that lists a part of 2 applies it
    crash_if = {"first": lambda parts: True, "cut": lambda parts: any(p.count == 2 for p in parts)}
    for name, crash in crash_if.items():
        def failing_save(self, parts):
            if crash(parts):
                raise Died()
            save(self, parts)

        monkeypatch.setattr(store.RunState, "save", failing_save)
        with pytest.raises(Died):
            _run(tmp_path, name, goal, Scrambled(0, chunk=3))
        monkeypatch.setattr(store.RunState, "save", save)
        _assert_same_rows(in_order, _rows(_run(tmp_path, name, goal, Scrambled(1, chunk=3))))


# --- bad input, no Ray installed ----------------------------------------------------------------
def _main_exit(capsys, *args) -> tuple[int, str]:
    with pytest.raises(SystemExit) as exit_info:
        command.main([*TINY, "--attempts", "2", *args])
    return exit_info.value.code, capsys.readouterr().err


def test_without_ray_installed_ray_says_how_to_install_it(monkeypatch, capsys, tmp_path):
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` raises ImportError, as where it is missing
    code, err = _main_exit(capsys, "--ray", "local", "--out", str(tmp_path / "x"))
    assert code == 2 and "pip install 'mogx[ray]'" in err
    assert not (tmp_path / "x" / "grasps.h5").exists()


def _closed_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.parametrize("args,message", [
    (["--ray", "nowhere"], "--ray 'nowhere' is not a Ray address; valid: local"),
    (["--ray", "host:99999"], "valid: local (start Ray on this machine), auto (join the running cluster) or HOST:PORT"),
    (["--ray", "local", "--shard", "0"], "--shard must be a positive integer, got 0"),
    (["--shard", "8"], "--shard 8 applies only with --ray"),
    pytest.param(["--ray", "127.0.0.1:{closed}"], "no Ray cluster answers there", marks=needs_ray),
])
def test_bad_ray_input_exits_2_with_a_message(args, message, capsys, tmp_path):
    args = [a.format(closed=_closed_port()) for a in args]
    code, err = _main_exit(capsys, *args, "--out", str(tmp_path / "x"))
    assert code == 2 and message in err, err
    assert not (tmp_path / "x" / "grasps.h5").exists()


@needs_ray
def test_an_address_nothing_answers_at_exits_2_from_the_command_line(tmp_path):
    result = _collect("--attempts", "2", "--ray", f"127.0.0.1:{_closed_port()}", "--out", str(tmp_path), check=False)
    assert result.returncode == 2 and "no Ray cluster answers there" in result.stderr, result.stderr


# --- on a Ray cluster ---------------------------------------------------------------------------
@pytest.fixture(scope="module")
def cluster():
    """A Ray head on loopback with two CPU workers, for the module; stopped by its own process id.

    Ray (2.61) starts a head only with an authentication token; the cluster gets one of its
    own through RAY_AUTH_TOKEN, for the head, the drivers and this process, so that the test
    needs no ~/.ray/auth_token on the machine."""
    pytest.importorskip("ray")
    token_before = os.environ.get("RAY_AUTH_TOKEN")
    os.environ["RAY_AUTH_TOKEN"] = ENV["RAY_AUTH_TOKEN"] = secrets.token_hex(32)
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    ray_cli = os.path.join(os.path.dirname(sys.executable), "ray")
    head = subprocess.Popen([ray_cli, "start", "--head", "--block", "--node-ip-address", "127.0.0.1",
                             "--port", str(port), "--num-cpus", "2", "--include-dashboard", "false",
                             "--disable-usage-stats"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, env=ENV, start_new_session=True)
    log = []
    for line in head.stdout:
        log.append(line)
        if "Ray runtime started" in line:
            break
    else:
        head.wait()
        pytest.fail("ray start failed:\n" + "".join(log))
    try:
        yield f"127.0.0.1:{port}", head.pid
    finally:
        head.terminate()  # `ray start --block` stops the processes it started
        head.wait(timeout=60)
        del ENV["RAY_AUTH_TOKEN"]
        if token_before is None:
            del os.environ["RAY_AUTH_TOKEN"]
        else:
            os.environ["RAY_AUTH_TOKEN"] = token_before


def test_ray_collection_gives_the_single_process_rows(cluster, reference, tmp_path):
    address, _ = cluster
    _collect("--attempts", "12", "--ray", address, "--shard", "3", "--out", str(tmp_path))
    _assert_same_rows(_rows(reference), _rows(tmp_path))
    with mogx.dataset.open(tmp_path) as ds:
        assert ds.attrs["backend"] == "native" and "ray cluster" in ds.attrs["device"]
    assert len(list((tmp_path / "parts").glob("*.h5"))) == 4  # a part a shard


def _shard_workers(head_pid: int) -> list:
    import psutil

    workers = []
    for process in psutil.Process(head_pid).children(recursive=True):
        try:
            if process.cmdline()[:1] == ["ray::shard_task"]:
                workers.append(process)
        except psutil.Error:
            pass
    return workers


def test_worker_killed_mid_shard_is_retried_without_losing_or_doubling_a_grasp(cluster, reference, tmp_path):
    address, head_pid = cluster
    cmd = [sys.executable, "-m", "mogx.collect", *TINY, "--attempts", "12", "--ray", address, "--shard", "3",
           "--out", str(tmp_path)]
    driver = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=ENV)
    deadline, killed = time.time() + 120, None
    while killed is None and time.time() < deadline and driver.poll() is None:
        workers = _shard_workers(head_pid)
        if workers:
            time.sleep(1.0)  # into the shard: its engine built, grasps simulating
            if workers[0] in _shard_workers(head_pid):
                workers[0].send_signal(signal.SIGKILL)
                killed = workers[0].pid
        time.sleep(0.05)
    _, err = driver.communicate(timeout=300)
    assert killed is not None, "no worker was seen running a shard"
    assert driver.returncode == 0, err
    rows = _rows(tmp_path)
    assert len(np.unique(rows["grasp_id"])) == len(rows["grasp_id"]) == 12
    _assert_same_rows(_rows(reference), rows)


def test_driver_killed_then_run_again_keeps_the_finished_shards(cluster, reference, tmp_path):
    address, _ = cluster
    args = [*TINY, "--attempts", "12", "--ray", address, "--shard", "3", "--out", str(tmp_path)]
    driver = subprocess.Popen([sys.executable, "-m", "mogx.collect", *args], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL, env=ENV)
    deadline = time.time() + 120
    while time.time() < deadline and not (tmp_path / "state" / "1").exists():
        time.sleep(0.05)  # kill it once the first shard is committed (orbax's step 1), the others still running
    driver.send_signal(signal.SIGKILL)
    driver.wait()
    with mogx.dataset.open(tmp_path) as ds:
        assert 0 < len(ds) < 12
    first = min((tmp_path / "parts").glob("*.h5"), key=lambda p: p.stat().st_mtime_ns)
    written = first.stat().st_mtime_ns
    _collect("--attempts", "12", "--ray", address, "--shard", "3", "--out", str(tmp_path))
    _assert_same_rows(_rows(reference), _rows(tmp_path))
    assert first.stat().st_mtime_ns == written  # kept, not run again


@needs_ray
def test_successes_goal_on_ray_local_stops_at_the_nth_success_as_one_process(tmp_path):
    """Shards of one grasp run ahead of the first success on two CPUs; the surplus is cut.
    (Seed 6 on the tiny pile: the first success is the sixth grasp.)"""
    goal = ["--seed", "6", "--successes", "1", "--max-attempts", "8"]
    _collect(*goal, "--batch", "4", "--out", str(tmp_path / "one"))
    _collect(*goal, "--ray", "local", "--shard", "1", "--out", str(tmp_path / "ray"))
    one, ray = _rows(tmp_path / "one"), _rows(tmp_path / "ray")
    assert one["success"].sum() == 1 and one["success"][-1]  # it stopped at the first success
    _assert_same_rows(one, ray)
    # one grasp a shard: a part per grasp up to the success, and the speculative shards past it are gone
    assert len(list((tmp_path / "ray" / "parts").glob("*.h5"))) == len(one["grasp_id"])


def test_commits_are_batched_and_every_part_is_committed_at_the_end(fake, tmp_path, monkeypatch):
    """With commits never due on time, a stream's end and the run's end commit: 2 saves for 6 parts, and the
    index lists every row."""
    saves, save = [], store.RunState.save
    monkeypatch.setattr(store, "COMMIT_SHARE", 1e9)
    monkeypatch.setattr(store.RunState, "save", lambda self, parts: (saves.append(len(parts)), save(self, parts)))
    out = _run(tmp_path, "batched", dict(attempts=7), Scrambled(0, chunk=3))
    assert len(saves) <= 2 and saves[-1] == 6  # at the first stream's end (with what is pending), at the other's
    assert _rows_in_part_files(out) == 14
    with mogx.dataset.open(out) as ds:
        assert len(ds) == 14
        rows = [5, 1, 5, 13]
        np.testing.assert_array_equal(ds.read("grasp_id", rows), ds["grasp_id"][rows])
        assert list(ds.read("object", rows)) == ["sphere", "sphere", "sphere", "cone"]


def test_progress_shows_each_kinds_rate_and_the_runs_time_to_its_goal(monkeypatch):
    import io

    from mogx.collect import progress

    class Counts:  # a store's counts: spheres 10 attempts 2 successes, cones none yet
        attempts = staticmethod(lambda i: (10, 0)[i])
        successes = staticmethod(lambda i: (2, 0)[i])
        finished = staticmethod(lambda i: False)

    run = RunConfig(streams=(("sphere", "large"), ("cone", "small")), attempts=None, successes=4,
                    max_attempts=50, n_objects=10, seed=0, grasp=GraspConfig())
    out = io.StringIO()  # not a terminal: log blocks
    shown = progress.Progress(run, Counts(), quiet=False, out=out)
    # spheres: 2 more successes at 1 in 5; cones: none yet, so up to their --max-attempts, and likely
    # 4 at the spheres' 1 in 5
    assert shown.remaining_attempts(0) == 10 and shown.remaining_attempts(1) == 50
    assert shown.expected_attempts(0) == 10 and shown.expected_attempts(1) == 20
    monkeypatch.setattr(progress, "LOG_EVERY_S", 0.0)
    shown.attempts_before = shown.successes_before = 0  # as if this run made them: a rate, so an ETA
    shown.update()
    text = out.getvalue()
    assert "sphere_large: attempts 10 successes 2 (20.0%)" in text and "cone_small: attempts 0" in text
    assert "successes/s" in text and " ETA " in text and "(at most " in text
    quiet = io.StringIO()
    progress.Progress(run, Counts(), quiet=True, out=quiet).update()
    assert quiet.getvalue() == ""
