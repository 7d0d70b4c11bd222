# Moving wheel loads over the paper's 132 m track with FDM concrete sleepers and an FDM subgrade block
# (3 m embankment over natural ground, viscoelastic sides and bottom) under the 20-sleeper core zone,
# lumped elsewhere. Track parameters: see moving_load.yaml; FDM defaults: cosim schema (fdm.*).
title: moving loads, FDM sleepers and subgrade under the core zone, 300 km/h
seed: 1
speed_kmh: 300
dt_s: 1.0e-4
run_length_m: 30.0           # the leading axle runs from 22 m across the core zone (30-42 m) to 52 m
track:
  sleeper_spacing_m: 0.6
  length_m: 132.0
  zones:
    - {name: left_transition, sleepers: 50}
    - {name: core, sleepers: 20, sleeper: fdm, subgrade: fdm}
    - {name: right_transition, sleepers: 150}
loads:
  start_x_m: 22.0
  wheels:
    - {offset_m: 0.0,    vertical_N: 70000}
    - {offset_m: 2.5,    vertical_N: 70000}
    - {offset_m: 17.375, vertical_N: 70000}
    - {offset_m: 19.875, vertical_N: 70000}
fdm:
  sleeper: {spacing_m: 0.05}
  subgrade: {width_m: 8.0, depth_m: 6.0, spacing_m: 0.25, margin_m: 3.0}
outputs:
  observe:
    - {name: core_sleeper10, x_m: 35.7, rail: left}
    - {name: lumped_sleeper40, x_m: 24.3, rail: left}
  histories: [rail_displacement, rail_acceleration, ballast_displacement]
