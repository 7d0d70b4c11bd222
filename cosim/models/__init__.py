"""The physical sub-models, one participant (or family) each: loads, track, vehicle, DEM ballast, FDM bodies.

A model sees :mod:`cosim.core`, :mod:`cosim.numerics`, :mod:`cosim.config` and its own package, never a
partner model, a link or the scene.
"""
