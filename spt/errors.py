"""One exception type for every user-facing problem; the CLI prints it as a single line."""


class SPTError(Exception):
    """Bad input, a missing or corrupt file, an unknown parameter: anything the user can fix."""
