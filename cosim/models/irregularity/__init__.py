"""Track irregularities: spectra, seeded random samples, measured files, per-rail values."""

from .profile import CROSSLEVEL_BASE_M, Irregularity
from .spectra import COMPONENTS, SPECTRA, Spectrum, band_variance, get_spectrum

__all__ = ["COMPONENTS", "CROSSLEVEL_BASE_M", "SPECTRA", "Irregularity", "Spectrum", "band_variance",
           "get_spectrum"]
