"""Numerics shared by the models: time integrators, point springs, linear solvers, sub-cycling."""
