"""A persistent JAX compilation cache for the engine's compiled functions (the plan, the MJX rollouts)."""

import jax

from mogx.models.scene import cache_dir


def use_compilation_cache() -> None:
    """A persistent JAX compilation cache in $MOGX_CACHE/jax, unless one is configured: the plan and each
    MJX scene configuration compile once per machine, not once per process."""
    if jax.config.jax_compilation_cache_dir is None:
        jax.config.update("jax_compilation_cache_dir", str(cache_dir("jax")))
        jax.config.update("jax_persistent_cache_min_compile_time_secs", 1.0)
