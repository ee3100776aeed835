"""The 3-D SPH core (docs/space3d.md): kernels, neighbour list, pair cache, the corrected operators and the
Laplacian matrix, beside the 2-D core of ``isphcli.sph`` and sharing its dimension-free helpers. Not yet used
by the time step."""
