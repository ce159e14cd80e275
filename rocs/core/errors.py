"""The project's own error: the CLI turns it into a non-zero exit with its message."""


class RocsError(Exception):
    """A user-facing error: bad input, a bad file, an unknown name. The message says what
    and where (file, line, key) and is printed as is."""


class MeasurementError(RocsError):
    """A measurement that could not be made; the message is the reason stored with it.

    A marker that is never seen or a press that never touches the object is a fact about
    the experiment, not a bug: feature functions raise it with the reason, and
    :mod:`rocs.extraction` stores the affected values as failed with that reason. Input of
    the wrong shape or type is a :class:`RocsError` that propagates.
    """


class Interrupted(RocsError):
    """Work stopped by the user (Ctrl-C). The CLI reports it like any error, then leaves
    without the interpreter's teardown, so that Ctrl-C ends a command within a second."""
