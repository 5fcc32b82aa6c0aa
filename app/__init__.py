"""Human Factory's desktop editor (PySide6 + pyvistaqt) on facecore."""
