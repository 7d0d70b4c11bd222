"""Track irregularity power spectral densities.

Every spectrum here is returned ONE-SIDED in SI units against the angular
spatial frequency ``omega_rad_m`` (rad/m)::

    sigma^2 = integral_0^inf S(omega) d omega      [m^2]

Components (all as lengths in metres):

``vertical``
    vertical profile (mean of both rails), m.
``alignment``
    alignment (mean lateral position of both rails), m.
``crosslevel``
    cross-level as a HEIGHT difference ``z_left - z_right``, m.  The German
    spectrum gives it as an angle (rad^2/(rad/m)); it is converted with the
    rail-centre distance ``2 b = 1.5 m`` of that spectrum (height = angle x 2b).
``gauge``
    gauge deviation (positive = wider than nominal), m.

Sources and coefficients: ``/work/shared/reference/parameters.json``
(German high-speed spectra; FRA classes 1-6 after Hamid & Yang as reproduced
in Zhai's book; TB/T 3352-2014).  Conversions: FRA cm^2 -> m^2 (x1e-4);
TB/T S_f in mm^2/(1/m) with f = omega/(2 pi) -> S_omega = S_f(f) 1e-6/(2 pi).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

COMPONENTS = ("vertical", "alignment", "crosslevel", "gauge")

_GERMAN = {
    "low": {"Aa": 2.119e-7, "Av": 4.032e-7, "Ag": 5.32e-8},
    "high": {"Aa": 6.125e-7, "Av": 1.08e-6, "Ag": 1.032e-7},
}
_G_OC, _G_OR, _G_OS, _G_B = 0.8246, 0.0206, 0.438, 0.75

#: FRA class -> (Av, Aa, Os); A in cm^2 rad/m, Os in rad/m
_FRA = {
    1: (1.2107, 3.3634, 0.6046),
    2: (1.0181, 1.2107, 0.9308),
    3: (0.6816, 0.4128, 0.852),
    4: (0.5376, 0.3027, 1.1312),
    5: (0.2095, 0.0762, 0.8209),
    6: (0.0339, 0.0339, 0.438),
}
_FRA_K, _FRA_OC = 0.25, 0.8245

#: TB/T 3352-2014: breakpoints (1/m), A, n of S(f) = A / f^n, mm^2/(1/m)
_CHINA = {
    "vertical": ((0.0187, 0.0474, 0.1533), (1.0544e-5, 3.5588e-3, 1.9784e-2, 3.9488e-4),
                 (3.3891, 1.9271, 1.3643, 3.4516)),
    "alignment": ((0.045, 0.1234), (3.9513e-3, 1.1047e-2, 7.5633e-4), (1.867, 1.5354, 2.8171)),
    "crosslevel": ((0.0258, 0.1163), (3.6148e-3, 4.3685e-2, 4.5867e-3), (1.7278, 1.0461, 2.0939)),
    "gauge": ((0.109, 0.2938), (5.4978e-2, 5.0701e-3, 1.8778e-4), (0.8282, 1.9037, 4.5948)),
}


@dataclass(frozen=True)
class Spectrum:
    """A named track spectrum.

    Attributes
    ----------
    name : str
        ``german_low``, ``german_high``, ``china`` or ``fra1`` ... ``fra6``.
    wavelength_min_m, wavelength_max_m : float
        Wavelength range in which the spectrum is defined (validity).
    """

    name: str
    wavelength_min_m: float
    wavelength_max_m: float

    def psd(self, component: str, omega_rad_m) -> np.ndarray:
        """One-sided PSD in m^2/(rad/m) at ``omega_rad_m`` (rad/m)."""
        if component not in COMPONENTS:
            raise ValueError(f"unknown component {component!r}; expected one of {COMPONENTS}")
        w = np.asarray(omega_rad_m, dtype=float)
        if self.name.startswith("german"):
            return _german(self.name.split("_")[1], component, w)
        if self.name.startswith("fra"):
            return _fra(int(self.name[3:]), component, w)
        return _china(component, w)

    def check_band(self, wavelength_min_m: float, wavelength_max_m: float) -> str | None:
        """Return a message if the band leaves the validity range, else ``None``."""
        ok = (self.wavelength_min_m <= wavelength_min_m < wavelength_max_m <= self.wavelength_max_m)
        if ok:
            return None
        return (f"a wavelength band within [{self.wavelength_min_m:g}, {self.wavelength_max_m:g}] m "
                f"(min < max) for spectrum {self.name!r}")


def _german(level: str, comp: str, w: np.ndarray) -> np.ndarray:
    c = _GERMAN[level]
    w2 = w * w
    base = _G_OC**2 / ((w2 + _G_OR**2) * (w2 + _G_OC**2))
    if comp == "vertical":
        return c["Av"] * base
    if comp == "alignment":
        return c["Aa"] * base
    shape = base * w2 / (w2 + _G_OS**2)
    if comp == "crosslevel":  # angle spectrum (Av/b^2) -> height difference over 2b
        return (c["Av"] / _G_B**2) * shape * (2 * _G_B) ** 2
    return c["Ag"] * shape


def _fra(cls: int, comp: str, w: np.ndarray) -> np.ndarray:
    av, aa, os_ = _FRA[cls]
    w2 = w * w
    if comp in ("vertical", "alignment"):
        a = av if comp == "vertical" else aa
        s = _FRA_K * a * _FRA_OC**2 / (w2 * (w2 + _FRA_OC**2))
    else:
        s = 4 * _FRA_K * av * _FRA_OC**2 / ((w2 + _FRA_OC**2) * (w2 + os_**2))
    return s * 1e-4  # cm^2/(rad/m) -> m^2/(rad/m)


def _china(comp: str, w: np.ndarray) -> np.ndarray:
    brk, amp, expo = _CHINA[comp]
    f = w / (2 * np.pi)
    idx = np.searchsorted(np.asarray(brk), f, side="right")
    s_f = np.asarray(amp)[idx] / f ** np.asarray(expo)[idx]  # mm^2/(1/m)
    return s_f * 1e-6 / (2 * np.pi)


SPECTRA = {
    "german_low": Spectrum("german_low", 1.0, 120.0),
    "german_high": Spectrum("german_high", 1.0, 120.0),
    "china": Spectrum("china", 2.0, 200.0),
    **{f"fra{k}": Spectrum(f"fra{k}", 1.524, 304.8) for k in range(1, 7)},
}


def get_spectrum(name: str) -> Spectrum:
    """Return the :class:`Spectrum` called ``name`` (see :data:`SPECTRA`)."""
    try:
        return SPECTRA[name]
    except KeyError:
        raise ValueError(f"unknown spectrum {name!r}; expected one of {sorted(SPECTRA)}") from None


def band_variance(spectrum: Spectrum, component: str, wavelength_min_m: float,
                  wavelength_max_m: float, n: int = 20001) -> float:
    """Variance (m^2) of ``component`` between two wavelengths (log-spaced trapezoid)."""
    w = np.geomspace(2 * np.pi / wavelength_max_m, 2 * np.pi / wavelength_min_m, n)
    return float(np.trapezoid(spectrum.psd(component, w), w))
