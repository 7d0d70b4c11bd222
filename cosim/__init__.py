"""cosim: train–ballasted track–subgrade co-simulation (hybrid MBD–DEM–FDM)."""

__version__ = "0.1.0"
