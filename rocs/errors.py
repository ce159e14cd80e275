"""The project's own error: the CLI turns it into a non-zero exit with its message."""


class RocsError(Exception):
    """A user-facing error: bad input, a bad file, an unknown name. The message says what
    and where (file, line, key) and is printed as is."""
