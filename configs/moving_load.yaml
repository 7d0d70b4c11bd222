# Moving wheel loads over the paper's 132 m ballasted track (220 sleepers: 50 + 20 + 150).
#
# Sources of the defaults used here (values per rail / per rail seat):
#  - rail CHN60: E, m, Iy, Iz, GJ, rho*I0, hr, aa, bb: VTCM_simulation rail_params.yaml (via
#    shared/reference/vehicle3d.json track_ballasted_3D); kappa 0.5329 from Shock Vib. 2020:6878252 Tab. 2;
#    G = 7.9e10 Pa (same table).
#  - fasteners kz 60 MN/m, cz 50 kN s/m, ky 30 MN/m, cy 50 kN s/m: VTCM fastener_kv.yaml (Zhai 2004: 65 MN/m,
#    75 kN s/m). kx 40 MN/m, cx 50 kN s/m: assumed (no published ballasted-track value in the reference set).
#  - sleeper 237 kg, roll inertia 123.4 kg m^2, lateral 2 x 50 MN/m, 2 x 40 kN s/m, supports at +-0.95 m:
#    VTCM subrail_params.yaml.
#  - ballast block 341.3 kg, 240 MN/m, 58.8 kN s/m, shear 78 MN/m / 80 kN s/m; subgrade 65 MN/m, 31 kN s/m:
#    VTCM subrail_params.yaml (Zhai's book set).
#  - wheel load 70 kN: a 56 t CRH3-type coach over 8 wheels (paper: nominal ~80 kN with its vehicle).
title: moving wheel loads, paper track, 300 km/h
seed: 1
speed_kmh: 300
dt_s: 1.0e-4
run_length_m: 47.25          # the paper's effective running length
track:
  sleeper_spacing_m: 0.6
  length_m: 132.0
  elements_per_bay: 2
  zones:
    - {name: left_transition, sleepers: 50}
    - {name: core, sleepers: 20}
    - {name: right_transition, sleepers: 150}
  rail: {model: euler}
  ends: {type: absorbing, absorbing_bays: 12}
integrator: {method: wilson, theta: 1.4}
loads:
  start_x_m: 22.0            # leading axle on the left transition zone; the last axle starts at 2.125 m
  wheels:                    # a CRH3-type coach: wheelbase 2.5 m, bogie centres 17.375 m
    - {offset_m: 0.0,    vertical_N: 70000}
    - {offset_m: 2.5,    vertical_N: 70000}
    - {offset_m: 17.375, vertical_N: 70000}
    - {offset_m: 19.875, vertical_N: 70000}
outputs:
  observe:
    - {name: core_sleeper10, x_m: 35.7, rail: left}    # rail seat of sleeper 10 of the core zone (index 59)
    - {name: core_mid_bay, x_m: 36.0, rail: left}
  histories: [rail_displacement, rail_velocity, rail_acceleration, fastener_force, sleeper_displacement,
              ballast_displacement]
  snapshot_every_steps: 0
  flush_every_steps: 500
