"""isph: incompressible SPH for rigid bodies in viscous fluid (Tofighi et al., J. Comput. Phys. 297, 2015)."""

import os as _os

# The solver's parallel work runs in numba threads; BLAS threads on top of them only contend (docs/results.md,
# Threads). The limit is re-applied with threadpoolctl where the solver starts.
for _var in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "OMP_NUM_THREADS"):
    _os.environ.setdefault(_var, "1")

# numba's OpenMP layer first: its threads spin briefly between parallel regions, where the work-queue
# layer's sleep and are woken for each of the ~20 regions of a step (measured: docs/results.md, Threads).
# Results are bitwise the same with either layer.
# NUMBA_THREADING_LAYER, when set, still decides.
_os.environ.setdefault("NUMBA_THREADING_LAYER_PRIORITY", "omp tbb workqueue")

__version__ = "0.1.0"
