# CRH3/ICE3 (Velaro)-type trailer-like coach for the 38-DOF model of cosim.models.vehicle.  LOW CONFIDENCE:
# no complete public 3-D CRH3/Velaro set was found (shared reference vehicle3d.json caveats); the
# vertical-plane values come from the ICE3/Velaro E (AVE S-103) set and the lateral/longitudinal ones are
# borrowed from other sets as marked.  Prefer crh380a.yaml when a coherent set matters.
# Per-element convention: primary PER AXLE BOX, secondary PER BOGIE SIDE, anti-yaw damper PER DAMPER.
# Sources: [AVE] Goicolea (2014) AVE S-103 (ICE3/Velaro E) via parameters.json / vehicle3d.json
#   vehicle_cross_checks.AVE_S103_ICE3_Velaro_E_2D (halved to per axle box / per side);
#   [ICE] ICE set of a public 3-D vehicle-bridge code (vehicle3d.json ICE_3D_vehicle_bridge_code, motor);
#   [CRH3] CRH3 data sheet (vehicle3d.json CRH3_data_sheet_partial, low confidence);
#   [HD] Huo & Dai 2019 CRH-type 3-D set; [380A] the CRH380A file (see crh380a.yaml).
name: CRH3/ICE3-type coach (low confidence, mixed sources)
parameters:
  carbody_mass_kg: 47800.0          # [AVE] Mc
  carbody_Ixx_kg_m2: 115000.0       # [ICE] Jcx
  carbody_Iyy_kg_m2: 1957890.0      # [AVE] Ic (pitch)
  carbody_Izz_kg_m2: 1957890.0      # assumed equal to pitch inertia
  bogie_mass_kg: 3500.0             # [AVE] Mt
  bogie_Ixx_kg_m2: 2522.0           # [HD] Itx
  bogie_Iyy_kg_m2: 1715.0           # [AVE] It (pitch)
  bogie_Izz_kg_m2: 3100.0           # [HD] Itz
  wheelset_mass_kg: 1800.0          # [AVE] Mw
  wheelset_Ixx_kg_m2: 1200.0        # [ICE] Jwx
  wheelset_Iyy_kg_m2: 120.0         # [CRH3] wheelset_Iyy_motor
  wheelset_Izz_kg_m2: 1200.0        # assumed equal to Jwx
  wheel_radius_m: 0.46              # [AVE]/[CRH3] 920 mm wheel
  half_bogie_distance_m: 8.6875     # [AVE] lc (17.375 m, also [CRH3])
  half_wheelbase_m: 1.25            # [AVE] lt
  half_primary_span_m: 1.0          # [ICE] dw
  half_secondary_span_m: 0.95       # [ICE] ds
  half_yaw_damper_span_m: 1.35      # [380A] dsc
  carbody_cg_height_m: 1.75         # [CRH3] empty car bodies 1.73-1.79 m
  secondary_top_height_m: 0.95      # [ICE] car CG 0.8 m above the secondary plane
  secondary_bottom_height_m: 0.85   # assumed 0.1 m spring height
  bogie_cg_height_m: 0.55           # [ICE] secondary plane 0.3 m above the bogie CG
  sld_bogie_height_m: 0.8           # assumed (as [380A])
  sld_body_height_m: 0.8            # assumed (as [380A])
  yaw_damper_height_m: 0.45         # assumed (as [380A] 0.415)
  traction_rod_bogie_height_m: 0.4  # assumed (as [380A])
  traction_rod_body_height_m: 0.4   # assumed (as [380A])
  vehicle_length_m: 24.175          # CRH3/Velaro intermediate car length (public data, low confidence)
  kpx_N_m: 14700000.0               # [380A] effective (coil + arm node)
  kpy_N_m: 3000000.0                # [ICE] Kpy per side
  kpz_N_m: 1200000.0                # [AVE] K1 per axle box
  cpx_N_s_m: 0.0
  cpy_N_s_m: 0.0
  cpz_N_s_m: 10000.0                # [AVE] C1 per axle box
  ksx_N_m: 480000.0                 # assumed equal to Ksy
  ksy_N_m: 480000.0                 # [ICE] Ksy per side
  ksz_N_m: 350000.0                 # [AVE] K2 per side
  csx_N_s_m: 0.0
  csy_N_s_m: 30000.0                # [ICE] Csy per side
  csz_N_s_m: 20000.0                # [AVE] C2 per side
  krx_N_m_rad: 1000000.0            # [380A] anti-roll bar
  k_traction_rod_N_m: 7882000.0     # [380A]
  c_lateral_damper_N_s_m: 0.0       # lateral damping given as Csy above
  lateral_damper_x_offset_m: 0.0
  c_yaw_damper_N_s_m: 87000.0       # [380A] linear equivalent at 3 Hz (see crh380a.yaml)
  hertz_G_m_N23: 4.221e-08          # Zhai worn tread G = 3.86e-8 R^-0.115 at R = 0.46 m
  friction_coefficient: 0.3
  young_modulus_Pa: 2.06e+11
  poisson_ratio: 0.3
  kalker_poisson_ratio: 0.25
  rail_crown_radius_m: 0.3          # CHN60 / UIC60 crown R300
  wheel_transverse_radius_m: .inf
  half_contact_distance_m: 0.7465   # nominal taping-line distance (1353 + 2 x 70) / 2 mm
  conicity: 0.1                     # assumed: S1002CN/CHN60 new profiles are ~0.1-0.2 (flagged in the reference)
  contact_angle_rad: 0.025
  contact_angle_slope_rad_m: 0.0
  flange_gap_m: 0.008
  flange_stiffness_N_m: 1.0e+7
