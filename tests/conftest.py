import os
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "osmesa")
# MJX compiles are the slow part of the suite: keep them across runs.
CACHE = Path(os.environ.get("MOGX_TEST_CACHE", Path(__file__).resolve().parents[1] / ".cache"))
os.environ.setdefault("MOGX_CACHE", str(CACHE / "mogx"))

import jax  # noqa: E402
import pytest  # noqa: E402

jax.config.update("jax_compilation_cache_dir", str(CACHE / "jax"))
jax.config.update("jax_persistent_cache_min_compile_time_secs", 1.0)
jax.config.update("jax_persistent_cache_min_entry_size_bytes", 0)


@pytest.fixture(scope="session")
def reference(tmp_path_factory):
    """The tiny collection (tests/test_collect.py's TINY, 12 attempts, batch 4) that the collect and
    Ray tests compare their runs with: collected once per session."""
    from test_collect import _collect

    out = tmp_path_factory.mktemp("ref")
    _collect("--attempts", "12", "--batch", "4", "--out", str(out))
    return out
