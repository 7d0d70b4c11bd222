# CI smoke scene: a short track with real LIGGGHTS ballast under one sleeper.
# 20 sleepers (12 m), DEM under sleeper 9 (coarse "smoke" bed, ~4.2k spheres, grading x1.6), one axle of
# 70 kN per wheel at 300 km/h for 0.06 s, crossing the DEM sleeper. Track parameters: see moving_load.yaml.
title: CI smoke - DEM under one sleeper, moving axle, 300 km/h
seed: 1
speed_kmh: 300
dt_s: 1.0e-4
duration_s: 0.06
track:
  sleeper_spacing_m: 0.6
  # calibrated from the smoke bed: secant 62 MN/m per sleeper, seated to 40 kN (bench_bed_stiffness.py), = 2 x
  # 31 MN/m; Zhai's block shear stiffness scales with the same ballast modulus: 78 MN/m x 31/240
  ballast: {kz_N_m: 3.1e7, shear_k_N_m: 1.0e7}
  length_m: 12.0
  zones:
    - {name: left, sleepers: 9}
    - {name: dem, sleepers: 1, ballast: dem}
    - {name: right, sleepers: 10}
  ends: {type: absorbing, absorbing_bays: 4}
loads:
  start_x_m: 3.0
  wheels:
    - {offset_m: 0.0, vertical_N: 70000}
dem:
  bed: smoke
  micro_every_steps: 100
coupling: {scheme: explicit}
outputs:
  observe:
    - {name: dem_seat, x_m: 5.7, rail: left}
    - {name: lumped_seat, x_m: 3.9, rail: left}
  histories: [rail_displacement, rail_acceleration, fastener_force, sleeper_displacement]
