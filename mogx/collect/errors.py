"""The errors of a collection run, apart so that the shard sources can raise them without the command."""


class UsageError(Exception):
    """Bad input: reported with exit status 2 before any work."""


class ShardFailed(RuntimeError):
    """A shard could not be run (a Ray task failed past its retries): the run stops, resumable."""
