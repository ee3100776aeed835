"""isph: incompressible SPH for rigid bodies in viscous fluid (Tofighi et al., J. Comput. Phys. 297, 2015)."""

import os as _os

# The solver's parallel work runs in numba threads; BLAS threads on top of them only contend (a
# threaded dot product of a 60,000-vector was measured 600 times slower than a single-threaded one
# on a loaded 2-core machine). The limit is re-applied with threadpoolctl where the solver starts.
for _var in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "OMP_NUM_THREADS"):
    _os.environ.setdefault(_var, "1")

# numba's OpenMP layer was measured at ~8 ms per parallel region on a loaded 2-core machine against
# ~50 µs for its own work-queue layer; a step makes about 20 such regions.
_os.environ.setdefault("NUMBA_THREADING_LAYER", "workqueue")

__version__ = "0.1.0"
