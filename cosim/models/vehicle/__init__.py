"""38-DOF high-speed coach: parameters, matrices, wheel-rail contact, participant, measures."""

from .assembly import N_DOF, dof_labels
from .params import VehicleParams, load_vehicle_file, params_from_mapping
from .participant import VehicleParticipant

__all__ = ["N_DOF", "VehicleParams", "VehicleParticipant", "dof_labels", "load_vehicle_file",
           "params_from_mapping"]
