"""The co-simulation framework, railway-agnostic: the participant protocol and the coupling schemes.

Imports nothing of cosim but :mod:`cosim.errors`.
"""
