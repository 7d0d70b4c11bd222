"""cosim: train–ballasted track–subgrade co-simulation (hybrid MBD–DEM–FDM)."""

import os as _os

# Small dense eigen-problems and 2-core machines: oversubscribed BLAS threads make them ~100x slower.
# Effective only when cosim is imported before numpy (the CLI does); set it yourself otherwise.
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    _os.environ.setdefault(_var, "1")

__version__ = "0.1.0"
