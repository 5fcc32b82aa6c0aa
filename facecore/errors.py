"""The one error type of facecore, and the one for a long computation stopped on request."""


class FaceError(ValueError):
    """Bad input to a facecore function: the message names the argument and the value received."""


class Cancelled(FaceError):
    """A long computation was stopped by its ``cancel`` callback."""


def stop_if_cancelled(cancel, what: str) -> None:
    """Raise ``Cancelled`` when ``cancel`` (a callable returning True to stop, or None) says so;
    the long loops call it between steps that take well under 0.5 s."""
    if cancel is not None and cancel():
        raise Cancelled(f"{what} was cancelled")
