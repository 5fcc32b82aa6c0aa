"""The parametric head generator."""
from .conformation import Conformation
from .head import generate_face

__all__ = ["Conformation", "generate_face"]
