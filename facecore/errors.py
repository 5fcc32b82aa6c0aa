"""The one error type of facecore."""


class FaceError(ValueError):
    """Bad input to a facecore function: the message names the argument and the value received."""
