"""The errors of a collection run, apart so that the shard sources can raise them without the command."""

class ShardFailed(RuntimeError):
    """A shard could not be run (a Ray task failed past its retries): the run stops, resumable."""
