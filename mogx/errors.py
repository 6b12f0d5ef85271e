"""The package's one error for bad input: the commands report it with exit status 2, before any work."""


class UsageError(Exception):
    """Bad input, named with the valid choices."""
