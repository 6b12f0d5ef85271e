"""Sharded collection on a Ray cluster: what runs `python -m mogx.collect ... --ray ADDRESS`.

The driver (mogx.collect.schedule) plans the shards of grasp ids and writes every part, the
index and the run state; a Ray task only simulates one shard and returns its rows,
so the cluster's machines need no shared filesystem. Ray runs a shard again when
its worker dies (max_retries); the driver keeps one result per shard, so no grasp
is lost or doubled. How to start a cluster: docs/cluster.md.
"""

import re
import socket
import warnings

from mogx.collect.errors import ShardFailed
from mogx.collect.shards import EngineSpec, run_shard
from mogx.errors import UsageError
from mogx.rollout.engine import MJX_BACKENDS

INSTALL = "pip install 'mogx[ray]'"
ADDRESSES = "local (start Ray on this machine), auto (join the running cluster) or HOST:PORT"
MAX_RETRIES = 3  # runs of a shard after the first, when its worker dies
_ENGINES: dict = {}  # per worker process: a later shard of the same stream reuses the scene


def import_ray():
    try:
        import ray
    except ImportError:
        raise UsageError(f"--ray needs Ray, an optional extra of mogx: {INSTALL}") from None
    return ray


def check_address(address: str) -> None:
    if address in ("local", "auto"):
        return
    match = re.fullmatch(r"([^\s:]+):(\d+)", address)
    if match is None or not 0 < int(match[2]) < 65536:
        raise UsageError(f"--ray {address!r} is not a Ray address; valid: {ADDRESSES}")


def _probe(ray, address: str) -> None:
    """Fails at once where ray.init would wait minutes on an address nothing listens at."""
    if address == "auto":
        try:  # the address Ray itself would pick (RAY_ADDRESS or the last `ray start` here)
            address = ray._private.services.canonicalize_bootstrap_address_or_die("auto")
        except ConnectionError as error:
            raise UsageError(f"--ray auto: no running Ray cluster found ({error}); start one (docs/cluster.md), "
                             f"or use --ray local") from None
        except Exception:  # Ray's internals moved: let ray.init find it
            return
    host, port = address.rsplit(":", 1)
    try:
        socket.create_connection((host, int(port)), timeout=10).close()
    except OSError as error:
        raise UsageError(f"--ray {address}: no Ray cluster answers there ({error.strerror or error}); "
                         f"start one with `ray start --head` (docs/cluster.md)") from None


def shard_task(spec: EngineSpec, ids):
    """The body of a Ray task: one shard's rows (numpy arrays, returned to the driver)."""
    return run_shard(_ENGINES, spec, ids)


class RayShards:  # a mogx.collect.shards.ShardSource
    """Runs the shards as Ray tasks: one CPU each on native (1 mujoco thread), one GPU each on mjx.

    --backend auto is mjx when the cluster has GPUs and native otherwise, for the whole
    run: a data set has one backend, since native and mjx do not give identical rows.
    """

    def __init__(self, address: str, backend: str, batch: int, shard: int, quiet: bool):
        check_address(address)
        ray = import_ray()
        self._ray, self.batch, self.chunk, self.nthread = ray, batch, shard, 1
        self._owner = not ray.is_initialized()  # a caller's own ray.init is left as it is
        if self._owner:
            if address != "local":
                _probe(ray, address)
            try:
                with warnings.catch_warnings():
                    # Ray starts its processes by fork and exec, which JAX's warning on fork does not tell apart
                    warnings.filterwarnings("ignore", r"os\.fork\(\) was called", RuntimeWarning)
                    ray.init(address=address, log_to_driver=not quiet, logging_level="WARNING" if quiet else "INFO")
            except ConnectionError as error:
                raise UsageError(f"--ray {address}: cannot join the Ray cluster: {error}") from None
        try:
            self._setup(address, backend)
        except BaseException:
            self.close()
            raise

    def _setup(self, address: str, backend: str) -> None:
        gpus = self._ray.cluster_resources().get("GPU", 0)
        self.backend = ("mjx" if gpus else "native") if backend == "auto" else backend
        if self.backend in MJX_BACKENDS and not gpus:
            raise UsageError(f"--backend {self.backend} needs GPUs, and the Ray cluster at {address} has none; "
                             f"valid backends here: auto, native")
        self.resource = "GPU" if self.backend in MJX_BACKENDS else "CPU"
        options = dict(num_cpus=1, max_retries=MAX_RETRIES)
        if self.backend in MJX_BACKENDS:
            options["num_gpus"] = 1
        else:  # JAX only plans the grasps: on a GPU machine it must not take the GPU, once per worker
            options["runtime_env"] = {"env_vars": {"JAX_PLATFORMS": "cpu"}}
        self._task = self._ray.remote(shard_task).options(**options)
        what = "mujoco.batch, 1 thread a task" if self.backend == "native" else "MJX, 1 GPU a task"
        self.device = f"ray cluster ({address}): {self._slots()} {self.resource}s ({what})"

    def _slots(self) -> int:
        return int(self._ray.cluster_resources().get(self.resource, 0))

    @property
    def window(self) -> int:
        # two shards a worker: the next is queued there while the driver writes the last; read again each
        # time, since an autoscaling cluster grows
        return max(2 * self._slots(), 1)

    def submit(self, spec: EngineSpec, ids):
        return self._task.remote(spec, ids)

    def next_done(self, handles) -> tuple:
        ready, _ = self._ray.wait(handles, num_returns=1)
        try:
            return ready[0], self._ray.get(ready[0])
        except self._ray.exceptions.RayError as error:
            raise ShardFailed(f"a shard failed (Ray retries a dead worker's shard {MAX_RETRIES} times): "
                              f"{error}") from None

    def cancel(self, handle) -> None:
        self._ray.cancel(handle)  # a shard past a --successes goal: its rows are not needed

    def close(self) -> None:
        if self._owner and self._ray.is_initialized():
            self._ray.shutdown()
        self._owner = False

