"""The 3-D SPH core (docs/space3d.md, docs/space3d_bodies.md): kernels, neighbour list, pair cache, the corrected
operators, the Laplacian matrix and the rigid bodies, beside the 2-D core of ``isphcli.sph`` and sharing its
dimension-free helpers. The 3-D time step (``step/space3d``) runs them."""
