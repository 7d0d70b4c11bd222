# CRH380A-type intermediate coach (CRH2/CRH380 family), 38-DOF model of cosim.models.vehicle.
# Units are in the key names. Per-element convention: primary values PER AXLE BOX (8 per car),
# secondary values PER BOGIE SIDE = per air spring (4 per car), anti-yaw dampers PER DAMPER
# (2 per bogie), anti-roll bar, traction rod and secondary lateral damper PER BOGIE.
# Main source "CRH380A file": public MATLAB file 'Par_Vehicle_CRH380A_v6' (header: CRH380A vehicle
# parameters, after a SIMPACK model and CRH2-380.pdf), as collected in shared reference vehicle3d.json.
name: CRH380A-type coach
parameters:
  carbody_mass_kg: 40840.0          # CRH380A file, Mc
  carbody_Ixx_kg_m2: 110200.0       # CRH380A file, Jcx (roll)
  carbody_Iyy_kg_m2: 1666000.0      # CRH380A file, Jcy (pitch)
  carbody_Izz_kg_m2: 1572200.0      # CRH380A file, Jcz (yaw)
  bogie_mass_kg: 2280.0             # CRH380A file, Mt
  bogie_Ixx_kg_m2: 1847.0           # CRH380A file, Jtx
  bogie_Iyy_kg_m2: 1249.0           # CRH380A file, Jty
  bogie_Izz_kg_m2: 2280.0           # CRH380A file, Jtz (numerically equal to Mt in the file; kept, flagged)
  wheelset_mass_kg: 1901.8          # CRH380A file, Mw (v6; gives the reference static load 65.0 kN)
  wheelset_Ixx_kg_m2: 685.0         # CRH380A file, Jwx
  wheelset_Iyy_kg_m2: 76.0          # CRH380A file, Jwy (spin)
  wheelset_Izz_kg_m2: 685.0         # CRH380A file, Jwz
  wheel_radius_m: 0.43              # CRH380A file, R0 (860 mm new wheel)
  half_bogie_distance_m: 8.75       # CRH380A file, Lc (17.5 m bogie centres)
  half_wheelbase_m: 1.25            # CRH380A file, Lt (2.5 m wheelbase)
  half_primary_span_m: 1.0          # CRH380A file, dw
  half_secondary_span_m: 1.23       # CRH380A file, ds (2.46 m / 2)
  half_yaw_damper_span_m: 1.35      # CRH380A file, dsc (2.70 m / 2)
  carbody_cg_height_m: 1.52         # CRH380A file, heights above top of rail
  secondary_top_height_m: 1.0       # CRH380A file, air-spring upper plane
  secondary_bottom_height_m: 0.8    # CRH380A file, air-spring lower plane
  bogie_cg_height_m: 0.51           # CRH380A file
  sld_bogie_height_m: 0.797         # CRH380A file, secondary lateral damper, bogie end
  sld_body_height_m: 0.785          # CRH380A file, secondary lateral damper, car-body end
  yaw_damper_height_m: 0.415        # CRH380A file, anti-yaw damper (both ends)
  traction_rod_bogie_height_m: 0.38 # CRH380A file
  traction_rod_body_height_m: 0.3975  # CRH380A file
  vehicle_length_m: 25.0            # CRH380A intermediate car length over couplers (public data, low confidence)
  # primary suspension: coil spring + axle-box arm node in parallel (reference caveat: ~14.7 / 6.5 MN/m)
  kpx_N_m: 14700000.0               # CRH380A file: Kpx 0.98e6 + K_arm_node_x 13.72e6
  kpy_N_m: 6500000.0                # CRH380A file: Kpy 0.98e6 + K_arm_node_y 5.52e6
  kpz_N_m: 1176000.0                # CRH380A file, Kpz
  cpx_N_s_m: 0.0                    # none in the file
  cpy_N_s_m: 0.0                    # none in the file
  cpz_N_s_m: 19600.0                # CRH380A file, primary vertical damper c1 (linear range; series joint 4.9e6 N/m neglected)
  # secondary suspension (air springs)
  ksx_N_m: 168900.0                 # CRH380A file, Ksx
  ksy_N_m: 168900.0                 # CRH380A file, Ksy
  ksz_N_m: 260000.0                 # CRH380A file, Ksz
  csx_N_s_m: 0.0                    # none in the file
  csy_N_s_m: 0.0                    # CRH380A file: 0 (lateral damping by the separate damper below)
  csz_N_s_m: 40000.0                # CRH380A file, Csz
  krx_N_m_rad: 1000000.0            # CRH380A file, anti-roll torsion bar, per bogie
  k_traction_rod_N_m: 7882000.0     # CRH380A file, traction rod, per bogie
  c_lateral_damper_N_s_m: 58800.0   # CRH380A file, secondary lateral damper c1 (linear range), one per bogie (count assumed)
  lateral_damper_x_offset_m: 0.2    # CRH380A file, Lx_sld_bogie
  # anti-yaw damper: CRH380A file c1 = 2.4525e6 N s/m in series with 8.82e6 N/m (Maxwell element).
  # Linear equivalent damping at 3 Hz (typical hunting frequency): c / (1 + (w c / k)^2) = 8.7e4 N s/m.
  c_yaw_damper_N_s_m: 87000.0
  # wheel-rail contact
  hertz_G_m_N23: 4.253e-08          # Zhai worn (LM/LMA) tread G = 3.86e-8 R^-0.115 at R = 0.43 m
  friction_coefficient: 0.3         # reference wheel_rail_contact.friction_coefficient
  young_modulus_Pa: 2.06e+11         # reference E_wheel_rail
  poisson_ratio: 0.3                # reference nu (Hertz ellipse)
  kalker_poisson_ratio: 0.25        # Kalker C_ij table column (reference typical values use 0.25)
  rail_crown_radius_m: 0.3          # CHN60 head crown R300
  wheel_transverse_radius_m: .inf   # flat (conical) tread in the Hertz ellipse, as the reference typical values
  half_contact_distance_m: 0.7526   # LMA/CHN60 1:40 centred contact distance 1505.2 mm / 2 (reference README)
  conicity: 0.033                   # LMA/CHN60 1:40 equivalent conicity at 3 mm (reference README)
  contact_angle_rad: 0.0249         # LMA/CHN60 1:40 centred contact angle (reference README)
  contact_angle_slope_rad_m: 0.0    # d(delta_left)/dy for the conical model (pure cone: 0)
  flange_gap_m: 0.008               # lateral clearance before flange contact (conical model), assumed
  flange_stiffness_N_m: 1.0e+7       # linear flange contact stiffness (conical model), assumed
