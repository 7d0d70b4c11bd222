# The 38-DOF CRH380A-type coach over the paper's 132 m lumped ballasted track at 300 km/h,
# German low-interference irregularities (1-80 m), fixed seed. Track parameters: see moving_load.yaml.
# Vehicle parameters and their sources: configs/vehicles/crh380a.yaml.
title: CRH380A-type coach on the paper track, 300 km/h
seed: 1
speed_kmh: 300
dt_s: 1.0e-4                  # the coupling with the contact Jacobian is verified up to 1e-4 s (docs/vehicle.md)
run_length_m: 47.25          # the paper's effective running length
track:
  sleeper_spacing_m: 0.6
  length_m: 132.0
  zones:
    - {name: left_transition, sleepers: 50}
    - {name: core, sleepers: 20}
    - {name: right_transition, sleepers: 150}
vehicle:
  parameters_file: crh380a
  x_lead0_m: 27.0            # leading wheelset on the left transition zone; the last one at 2.0 m
  contact_geometry: conical
  irregularity:
    source: spectrum
    spectrum: german_low
    wavelength_min_m: 1.0
    wavelength_max_m: 80.0
    seed: 1
integrator: {method: wilson, theta: 1.4}
outputs:
  observe:
    - {name: core_sleeper10, x_m: 35.7, rail: left}
  histories: [rail_displacement, rail_acceleration, fastener_force, sleeper_displacement, ballast_displacement]
  record_every_steps: 1       # 10 kHz output
