"""fdm: explicit staggered-grid finite differences for linear elastodynamics.

Independent of :mod:`cosim`.
"""

__version__ = "0.1.0"
