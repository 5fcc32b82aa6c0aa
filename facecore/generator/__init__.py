"""The parametric head generator (``head`` imports scipy.interpolate and triangle on first use)."""
from .conformation import Conformation


def generate_face(**conformation):
    """A new face from conformation parameters: see ``facecore.generator.head.generate_face``."""
    from .head import generate_face as generate

    return generate(**conformation)


__all__ = ["Conformation", "generate_face"]
