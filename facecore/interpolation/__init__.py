"""Shape interpolation (design: "shape interpolation"): planes, profiles, grids, the face's
bands, and morphs between faces whose meshes differ."""
