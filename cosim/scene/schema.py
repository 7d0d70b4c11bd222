"""The scene schema: the scene's keys and sections (:mod:`cosim.config.scene_schema`) with the models' own."""

from __future__ import annotations

from dataclasses import replace

from ..config.scene_schema import scene_section
from ..models.dem.schema import DEM_SECTION
from ..models.fdm_bodies.schema import FDM_SECTION
from ..models.vehicle.schema import VEHICLE_SECTION

SCENE = scene_section(replace(VEHICLE_SECTION, optional=True), DEM_SECTION, FDM_SECTION)
