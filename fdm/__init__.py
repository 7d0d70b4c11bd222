"""fdm: explicit staggered-grid finite differences for linear elastodynamics.

Independent of :mod:`cosim`. Main entry points: :class:`Grid`,
:func:`material_from_E_nu`, :func:`layered_material`, :class:`ElasticSolver`,
and the bodies :class:`SleeperBody` and :class:`SubgradeBlock`.
"""

from .bodies import SleeperBody, SubgradeBlock
from .boundary import FaceCondition
from .errors import FdmError, FdmInputError, FdmResolutionWarning, FdmStabilityError
from .grid import Grid
from .material import Material, check_resolution, layered_material, material_from_E_nu, points_per_wavelength
from .solver import ElasticSolver

__version__ = "0.1.0"

__all__ = [
    "ElasticSolver", "FaceCondition", "FdmError", "FdmInputError", "FdmResolutionWarning", "FdmStabilityError",
    "Grid", "Material", "SleeperBody", "SubgradeBlock", "check_resolution", "layered_material",
    "material_from_E_nu", "points_per_wavelength",
]
