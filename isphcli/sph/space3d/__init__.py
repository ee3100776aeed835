"""Three-dimensional counterparts of the SPH core."""
