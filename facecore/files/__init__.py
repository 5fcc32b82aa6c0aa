"""File formats: mesh files (OBJ, PLY, STL, OFF, glTF; legacy VTK), project files (.hfp) and
the atomic writer every save goes through."""
