# mooredsim — the study case of the paper: "Volcán del Teide" ferry at Berth 3,
# Africa basin, Las Palmas Port.  Every value cites the paper (Table/Fig./Section)
# or is an assumption explained in config/README.md.  SI units; degrees only in keys
# ending in _deg.  Conventions: docs/conventions.md.
#
# Tables (CSV) live next to this file; their paths are relative to the workflow
# directory (the repository root) and every column is documented in config/README.md.
# Validate with:  mooredsim check-config config/config.yaml [config/quick.yaml]

results_dir: results

constants:
  rho_kg_m3: 1025.0          # sea water density (assumption, standard)
  g_m_s2: 9.81

ship:
  name: "Volcán del Teide"   # Table 1
  loa_m: 171.55              # Table 1
  lpp_m: 159.0               # Table 1
  beam_m: 26.4               # Table 1
  depth_m: 9.5               # Table 1, depth to main deck
  design_draught_m: 6.4      # Table 1
  deadweight_t: 4850.0       # Table 1
  draught_m: 6.4             # event draught (assumption: design draught)
  hull:                      # parametric hull (assumptions, config/README.md)
    mesh_file: null          # or a path to a mesh Capytaine/meshio reads
    block_coefficient: 0.60
    midship_coefficient: 0.97
    bilge_radius_m: 2.0
    entrance_length_fraction: 0.35   # fraction of Lpp over which the bow tapers
    run_length_fraction: 0.30        # fraction of Lpp over which the stern tapers
    transom_width_fraction: 0.70     # transom half-width / half-beam at the waterline
  gm_m: 2.0                  # transverse metacentric height (assumption); KG follows
  radii_of_gyration_m:       # about the CoG (assumptions: 0.38 B, 0.25 Lpp, 0.26 Lpp)
    roll: 10.0
    pitch: 39.75
    yaw: 41.3
  midship_x_m: 0.0           # midship position along the berth, berth frame x
  windage:                   # projected areas above the waterline (assumptions)
    frontal_area_m2: 620.0
    lateral_area_m2: 3400.0
    lateral_centroid_height_m: 12.0   # above the waterline
  sensor_ship_m: {x: 10.0, y: 0.0, z: 18.0}   # IMU position: from midship, centreline, baseline (assumption)
  fairleads_table: config/fairleads.csv       # ship frame: x from midship, y from centreline (port +), z from baseline

berth:
  depth_lwl_m: 21.4          # Section 2.1
  tidal_range_m: 3.0         # Section 2.1
  orientation_deg: 0.0       # azimuth of the berth x axis (north), Section 2.1 / Fig. 1b
  pier:                      # double-side pier, five discontinuous caissons, Section 2.1
    length_m: 166.0          # Section 2.1
    width_m: 13.0            # Section 2.1
    deck_level_m: 4.5        # deck above LWL (assumption)
    caissons_table: config/caissons.csv    # 5 caissons (Section 2.1; layout assumption)
  bollards_table: config/bollards.csv      # Fig. 2 (positions estimated, assumption)
  fenders_table: config/fenders.csv        # F01-F05, Section 2.1 / Fig. 2
  fender_curves_table: config/fender_curves.csv  # normalised reaction-deflection curves
  fender_v_reg_ms: 0.01      # regularisation speed of the Coulomb friction law (config/README.md)

hydro:
  mesh:
    panels_length: 50        # panels along the hull (half hull, symmetric mesh)
    panels_girth: 12         # panels around the half girth
    lid_depth_m: 0.7         # lid below the waterline for irregular-frequency removal
    spacing: graded          # clustered toward bilge, waterline and ends (docs/hydro.md)
    lid_panels_length: 25    # lid stations (the lid only suppresses irregular frequencies)
    lid_panels_width: 4      # lid panels across the half lid
  omega_min_rad_s: 0.04
  omega_max_rad_s: 3.0
  n_omega: 75
  wave_direction_step_deg: 15.0
  sea_level_m: 1.5           # mean sea level above LWL used for the water depth
  lid_omega_fraction: 0.95   # lid only from 0.95 x the first irregular frequency (1.28 rad/s here)
  deep_water_kh: null        # finite depth everywhere (k h >= 6 still changes heave A by 7 %: docs/hydro.md)
  quay_wall:
    enabled: false           # open water: the pier is discontinuous (Section 2.3.1)
    gap_m: 2.0
  caissons:                  # the pier's caissons as fixed bodies in the panel model (docs/hydro.md)
    enabled: false           # an option: open water stays the default (cost and RAO figures in docs/hydro.md)
    panel_size_m: 3.0        # caisson wall panels (horizontal; vertical cosine-clustered to the surface)
    damping_lid_epsilon: 0.05  # damping lid on the hull-caisson gap (Chen 2005); 0 = undamped free surface
  retardation:
    memory_s: 90.0
    taper: cosine            # taper shape over the last 25 % of the memory
    tail: power_law          # B above the mesh limit -> fitted algebraic tail before the transform (docs/hydro.md)
    added_mass_inf: ogilvie  # A_inf consistent with A(omega) and K(t); panel: Capytaine's omega = inf value
  state_space:                # frequency-domain fit of B + i w (A - A_inf), passive 6x6 (docs/hydro.md)
    max_order: 16              # states per coupling at most (the fits use 4-14 on the study hull)
    impedance_error_max: 0.03  # RAO error ~ impedance error, to first order: the 3 % RAO target
    damping_error_max: 0.03    # of max B_ii: the decrement error where B is small (roll) stays ~ 3 %, within the 10 % target
    impedance_error_target: 0.01  # what the fit aims at (orders grow to meet it): 1 % of the 3 % target
    damping_error_target: 0.02    # likewise for the damping error
    passivity_eig_min: -1.0e-9 # realised damping matrix positive semidefinite at every omega (round-off: B(0) = 0 exactly)

simulation:
  duration_s: 10800.0        # 3 h, Section 2.3.1
  dt_s: 0.2                  # Section 2.3.1
  ramp_s: 300.0              # run-up ramp, discarded from outputs (assumption)
  seeds: [11, 23, 37]        # three fixed seeds, Section 2.3.1
  radiation: state_space     # or: convolution
  integrator: verlet         # one force evaluation per step (docs/solver.md); rk4: the reference
  effects:                   # name: parameters (presence enables the effect)
    first_order_waves: {}
    slow_drift: {}
    wind: {}
  user_effect_modules: []    # importable modules that register extra effects

analysis:
  bin_width_motion: 0.05     # m or deg, Section 2.3.2.1
  bin_width_acc_ms2: 0.025   # Section 2.3.2.1
  bin_width_tzz_motion_s: 2.5
  bin_width_tzz_acc_s: 1.5
  f_max_hz: 0.33             # Section 2.3.2.2
  segment_s: 600.0           # one Welch segment length for model and measurement (assumption)

mooring:
  lines_table: config/lines.csv            # L1-L9: role, fairlead, bollard (Fig. 3, Table 4)
  curves_table: config/line_curves.csv     # strain -> tension/MBL, four types (Table 3)
  mbl_table: config/line_mbl.csv           # MBL by diameter, polysteel (estimate, README)
  plans:                                   # Fig. 3: head - fore spring - aft spring - aft breast - stern
    a: [L1, L2, L3, L4, L5, L6, L8]        # no aft breast line (Section 3.2, Figs. 9-11)
    b: [L1, L2, L3, L4, L5, L6, L7, L8]    # + pretensioned aft breast L7 (Table 4 lists L1-L8)
    c: [L1, L2, L3, L4, L5, L6, L7, L8, L9]  # + second stern line L9 (Section 3.2)

events:                                    # Table 2; plans Fig. 3 (assignment: README)
  A: {date: "2020-02-03", start_hour: 19, duration_h: 5, plan: a}
  B: {date: "2020-02-04", start_hour: 17, duration_h: 7, plan: b}   # validation event (Section 3.1)
  C: {date: "2020-02-10", start_hour: 19, duration_h: 5, plan: a}
  D: {date: "2020-02-11", start_hour: 16, duration_h: 8, plan: a}
  E: {date: "2020-02-18", start_hour: 17, duration_h: 7, plan: c}   # calibration event (Section 3.1)
hours_table: config/hours.csv              # 32 hourly forcing records spanning Table 2's ranges
calibration_event: E                       # all 648 configurations run on E (Section 3.1)
validation_event: B                        # Section 3.1

catalog:                                   # Table 3: 3 x 6 x 4 x 3 x 3 = 648 configurations
  size: 648
  subset: null                             # null = all; or a list of config_id to run
  top_fraction: 0.05                       # configurations above the 95th percentile per hour (Section 3.1)
  table4_table: config/table4.csv          # Table 4 (Range 115 and Opt. 1) as reference data
  factors:                                 # config_id = row-major index over the factors (last fastest)
    - name: diameter
      column: diameter_mm
      targets: lines
      levels:
        thin:  {L1: 64, L2: 64, L3: 64, L4: 64, L5: 68, L6: 68, L7: 68, L8: 68, L9: 68}
        opt1:  {L1: 68, L2: 68, L3: 68, L4: 68, L5: 72, L6: 72, L7: 75, L8: 72, L9: 72}
        thick: {L1: 75, L2: 75, L3: 72, L4: 72, L5: 75, L6: 75, L7: 75, L8: 75, L9: 75}
    - name: pretension
      column: pretension_kN
      targets: lines
      levels:
        slack:     {L1: 20,  L2: 20,  L3: 0,   L4: 20,  L5: 0,   L6: 0,   L7: 50,  L8: 20,  L9: 20}
        low:       {L1: 30,  L2: 30,  L3: 20,  L4: 30,  L5: 30,  L6: 30,  L7: 100, L8: 30,  L9: 30}
        opt1:      {L1: 50,  L2: 50,  L3: 0,   L4: 70,  L5: 70,  L6: 70,  L7: 180, L8: 70,  L9: 70}
        moderate:  {L1: 60,  L2: 60,  L3: 50,  L4: 50,  L5: 60,  L6: 60,  L7: 120, L8: 60,  L9: 60}
        high:      {L1: 100, L2: 100, L3: 70,  L4: 100, L5: 100, L6: 100, L7: 150, L8: 120, L9: 120}
        very_high: {L1: 120, L2: 120, L3: 100, L4: 100, L5: 120, L6: 120, L7: 200, L8: 150, L9: 150}
    - name: curve
      column: curve
      targets: lines
      levels:                              # one curve for all lines of a configuration
        high_new: high_new
        high_used: high_used
        low_new: low_new
        low_used: low_used
    - name: hysteresis
      column: hysteresis_pct
      targets: fenders
      levels:
        none: {F01: 0, F02: 0, F03: 0, F04: 0, F05: 0}
        opt1: {F01: 20, F02: 0, F03: 0, F04: 0, F05: 0}
        uniform10: {F01: 10, F02: 10, F03: 10, F04: 10, F05: 10}
    - name: z_hanging
      column: z_offset_m
      targets: [F01, F04]                  # hanging cylindrical fenders (Table 3: Z +/- 0.5 m)
      levels:
        drawings: {F01: 0.0, F04: 0.0}
        opt1: {F01: 0.0, F04: 0.5}
        lowered: {F01: -0.5, F04: -0.5}
  reference:                               # Table 4, Opt. 1 (curve new/used: assumption, README)
    opt1:
      L1: {diameter_mm: 68, pretension_kN: 50, curve: low_new}
      L2: {diameter_mm: 68, pretension_kN: 50, curve: low_new}
      L3: {diameter_mm: 68, pretension_kN: 0, curve: low_new}
      L4: {diameter_mm: 68, pretension_kN: 70, curve: low_new}
      L5: {diameter_mm: 72, pretension_kN: 70, curve: low_new}
      L6: {diameter_mm: 72, pretension_kN: 70, curve: low_new}
      L7: {diameter_mm: 75, pretension_kN: 180, curve: low_new}
      L8: {diameter_mm: 72, pretension_kN: 70, curve: low_new}
      F01: {hysteresis_pct: 20, z_offset_m: 0.0}
      F02: {hysteresis_pct: 0}
      F03: {hysteresis_pct: 0}
      F04: {hysteresis_pct: 0, z_offset_m: 0.5}
      F05: {hysteresis_pct: 0}

operability:                               # Section 3.2
  spectral_types_table: config/spectral_types.csv   # Table 5 (three partitions, prob. occurrence)
  plans: [a, b, c]                         # Figs. 9-13 c.a-c.c
  sea_level_m: 1.5                         # Section 3.2: all operability runs
  wind: false                              # Section 3.2: no forcing wind
  motion_limits:                           # maximum amplitudes, Section 3.2 (PIANC 1995 ferries/RoRo)
    surge_m: 0.4
    sway_m: 0.6
    heave_m: 0.4
    roll_deg: 2.0
    pitch_deg: 0.5
    yaw_deg: 0.5
  classes:                                 # % of threshold or of MBL, Section 3.2 / Figs. 9-13
    - {name: green, lower_pct: 0.0, upper_pct: 50.0}
    - {name: yellow, lower_pct: 50.0, upper_pct: 75.0}
    - {name: orange, lower_pct: 75.0, upper_pct: 100.0}
    - {name: red, lower_pct: 100.0, upper_pct: null}

campaign:
  source: synthetic                        # "synthetic" or a folder of measured data (docs)
  truth_file: config/truth.yaml            # hidden truth of the synthetic campaign (written later)
  protocol: full                           # full: catalog on every event; paper: catalog on E only
  max_gap_s: 2.0                           # NaN gaps up to this are interpolated, longer ones split a record
  min_duration_s: 3000.0                   # a record shorter than this is an error (an hour is 3600 s)
  sensor:                                  # the instrument chain the model output passes through (docs/measurements.md)
    gravity_leakage: false                 # the IMU output is gravity-compensated (assumption)
    highpass: {channels: [heave], order: 2, corner_period_s: 25.0}   # IMU heave high-pass (diagnosis notes)
    demean: [surge, sway, heave]           # displacements reported about their record mean
