# JSON Schema (draft 2020-12) of the mooredsim configuration (config/config.yaml and
# overlays).  Structure and types only; the semantic checks (cross references between
# tables, catalog size, hours table contents, time step) are in
# mooredsim.config.validate.  Every key is documented in config/README.md.
# workflow/schemas/config.schema.yaml is a symlink to this file.
$schema: "https://json-schema.org/draft/2020-12/schema"
title: mooredsim configuration
type: object
additionalProperties: false
required: [results_dir, constants, ship, berth, hydro, simulation, analysis, mooring,
           events, hours_table, catalog, operability, campaign]
$defs:
  pos: {type: number, exclusiveMinimum: 0}
  nonneg: {type: number, minimum: 0}
  deg360: {type: number, minimum: 0, exclusiveMaximum: 360}
  highpass:
    anyOf:
      - {type: "null"}
      - type: object
        additionalProperties: false
        required: [channels]
        properties:
          channels:
            type: array
            items: {enum: [surge, sway, heave, roll, pitch, yaw, acc_x, acc_y, acc_z]}
          order: {enum: [1, 2]}
          corner_period_s: {type: number, exclusiveMinimum: 0}
  channel_table:
    description: channel name -> non-negative number (SI channel units)
    type: object
    additionalProperties: false
    properties:
      surge: {$ref: "#/$defs/nonneg"}
      sway: {$ref: "#/$defs/nonneg"}
      heave: {$ref: "#/$defs/nonneg"}
      roll: {$ref: "#/$defs/nonneg"}
      pitch: {$ref: "#/$defs/nonneg"}
      yaw: {$ref: "#/$defs/nonneg"}
      acc_x: {$ref: "#/$defs/nonneg"}
      acc_y: {$ref: "#/$defs/nonneg"}
      acc_z: {$ref: "#/$defs/nonneg"}
  path: {type: string, minLength: 1}
  name: {type: string, pattern: "^[A-Za-z0-9_]+$"}
  xyz:
    type: object
    additionalProperties: false
    required: [x, y, z]
    properties: {x: {type: number}, y: {type: number}, z: {type: number}}
  factor_value:
    anyOf:
      - {type: number}
      - {type: string}
      - type: object
        minProperties: 1
        additionalProperties: {anyOf: [{type: number}, {type: string}]}
properties:
  results_dir: {$ref: "#/$defs/path", default: results}
  constants:
    type: object
    additionalProperties: false
    properties:
      rho_kg_m3: {$ref: "#/$defs/pos", default: 1025.0}
      g_m_s2: {$ref: "#/$defs/pos", default: 9.81}
  ship:
    type: object
    additionalProperties: false
    required: [name, loa_m, lpp_m, beam_m, depth_m, design_draught_m, draught_m, hull,
               gm_m, radii_of_gyration_m, midship_x_m, windage, sensor_ship_m, fairleads_table]
    properties:
      name: {type: string}
      loa_m: {$ref: "#/$defs/pos"}
      lpp_m: {$ref: "#/$defs/pos"}
      beam_m: {$ref: "#/$defs/pos"}
      depth_m: {$ref: "#/$defs/pos"}
      design_draught_m: {$ref: "#/$defs/pos"}
      deadweight_t: {$ref: "#/$defs/nonneg"}
      draught_m: {$ref: "#/$defs/pos"}
      hull:
        type: object
        additionalProperties: false
        required: [block_coefficient]
        properties:
          mesh_file: {anyOf: [{type: "null"}, {$ref: "#/$defs/path"}], default: null}
          block_coefficient: {type: number, exclusiveMinimum: 0, maximum: 1}
          midship_coefficient: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.97}
          bilge_radius_m: {$ref: "#/$defs/nonneg", default: 2.0}
          entrance_length_fraction: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.5, default: 0.35}
          run_length_fraction: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.5, default: 0.30}
          transom_width_fraction: {type: number, minimum: 0, maximum: 1, default: 0.70}
      gm_m: {$ref: "#/$defs/pos"}
      radii_of_gyration_m:
        type: object
        additionalProperties: false
        required: [roll, pitch, yaw]
        properties: {roll: {$ref: "#/$defs/pos"}, pitch: {$ref: "#/$defs/pos"}, yaw: {$ref: "#/$defs/pos"}}
      midship_x_m: {type: number}
      windage:
        type: object
        additionalProperties: false
        required: [frontal_area_m2, lateral_area_m2, lateral_centroid_height_m]
        properties:
          frontal_area_m2: {$ref: "#/$defs/pos"}
          lateral_area_m2: {$ref: "#/$defs/pos"}
          lateral_centroid_height_m: {$ref: "#/$defs/nonneg"}
          lateral_centroid_x_m: {type: number, default: 0.0}
      sensor_ship_m: {$ref: "#/$defs/xyz"}
      fairleads_table: {$ref: "#/$defs/path"}
  berth:
    type: object
    additionalProperties: false
    required: [depth_lwl_m, tidal_range_m, orientation_deg, pier, bollards_table,
               fenders_table, fender_curves_table]
    properties:
      depth_lwl_m: {type: number}
      tidal_range_m: {$ref: "#/$defs/nonneg"}
      orientation_deg: {$ref: "#/$defs/deg360"}
      pier:
        type: object
        additionalProperties: false
        required: [length_m, width_m, deck_level_m, caissons_table]
        properties:
          length_m: {$ref: "#/$defs/pos"}
          width_m: {$ref: "#/$defs/pos"}
          deck_level_m: {type: number}
          caissons_table: {$ref: "#/$defs/path"}
      bollards_table: {$ref: "#/$defs/path"}
      fenders_table: {$ref: "#/$defs/path"}
      fender_curves_table: {$ref: "#/$defs/path"}
      fender_v_reg_ms: {$ref: "#/$defs/pos", default: 0.01}
  hydro:
    type: object
    additionalProperties: false
    required: [mesh, omega_min_rad_s, omega_max_rad_s, n_omega, wave_direction_step_deg]
    properties:
      mesh:
        type: object
        additionalProperties: false
        properties:
          panels_length: {type: integer, minimum: 4, default: 60}
          panels_girth: {type: integer, minimum: 2, default: 12}
          lid_depth_m: {$ref: "#/$defs/nonneg", default: 0.7}
          spacing: {enum: [graded, uniform], default: uniform}
          lid_panels_length: {type: [integer, "null"], minimum: 2, default: null}
          lid_panels_width: {type: [integer, "null"], minimum: 1, default: null}
      omega_min_rad_s: {$ref: "#/$defs/pos"}
      omega_max_rad_s: {$ref: "#/$defs/pos"}
      n_omega: {type: integer, minimum: 2}
      wave_direction_step_deg: {type: number, exclusiveMinimum: 0, maximum: 180}
      sea_level_m: {type: number, default: 1.5}
      lid_omega_fraction: {type: number, minimum: 0, maximum: 1, default: 0.0}
      deep_water_kh: {type: [number, "null"], exclusiveMinimum: 0, default: null}
      quay_wall:
        type: object
        additionalProperties: false
        properties:
          enabled: {type: boolean, default: false}
          gap_m: {$ref: "#/$defs/nonneg", default: 2.0}
      caissons:
        type: object
        additionalProperties: false
        properties:
          enabled: {type: boolean, default: false}
          panel_size_m: {$ref: "#/$defs/pos", default: 3.0}
          damping_lid_epsilon: {$ref: "#/$defs/nonneg", default: 0.05}
      retardation:
        type: object
        additionalProperties: false
        properties:
          memory_s: {$ref: "#/$defs/pos", default: 90.0}
          taper: {enum: [cosine, none], default: cosine}
          tail: {enum: [power_law, none], default: none}
          added_mass_inf: {enum: [ogilvie, panel], default: panel}
      state_space:
        type: object
        additionalProperties: false
        properties:
          max_order: {type: integer, minimum: 2, maximum: 30, default: 16}
          impedance_error_max: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.03}
          damping_error_max: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.03}
          impedance_error_target: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.01}
          damping_error_target: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.02}
          passivity_eig_min: {type: number, minimum: -1, maximum: 0, default: -1.0e-9}
  simulation:
    type: object
    additionalProperties: false
    required: [duration_s, dt_s, seeds]
    properties:
      duration_s: {$ref: "#/$defs/pos"}
      dt_s: {$ref: "#/$defs/pos"}
      ramp_s: {$ref: "#/$defs/nonneg", default: 300.0}
      seeds:
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: integer, minimum: 0}
      radiation: {enum: [state_space, convolution], default: state_space}
      integrator: {enum: [verlet, rk4], default: verlet}
      effects:
        type: object
        default: {}
        propertyNames: {$ref: "#/$defs/name"}
        additionalProperties: {type: object}
      user_effect_modules:
        type: array
        default: []
        items: {type: string, pattern: "^[A-Za-z_][A-Za-z0-9_.]*$"}
  analysis:
    type: object
    additionalProperties: false
    properties:
      bin_width_motion: {$ref: "#/$defs/pos", default: 0.05}
      bin_width_acc_ms2: {$ref: "#/$defs/pos", default: 0.025}
      bin_width_tzz_motion_s: {$ref: "#/$defs/pos", default: 2.5}
      bin_width_tzz_acc_s: {$ref: "#/$defs/pos", default: 1.5}
      f_max_hz: {$ref: "#/$defs/pos", default: 0.33}
      segment_s: {$ref: "#/$defs/pos", default: 600.0}
      pdf_n_bins: {type: integer, minimum: 1, default: 100}
  mooring:
    type: object
    additionalProperties: false
    required: [lines_table, curves_table, mbl_table, plans]
    properties:
      lines_table: {$ref: "#/$defs/path"}
      curves_table: {$ref: "#/$defs/path"}
      mbl_table: {$ref: "#/$defs/path"}
      plans:
        type: object
        minProperties: 1
        propertyNames: {$ref: "#/$defs/name"}
        additionalProperties:
          type: array
          minItems: 1
          uniqueItems: true
          items: {type: string}
  events:
    type: object
    minProperties: 1
    propertyNames: {$ref: "#/$defs/name"}
    additionalProperties:
      type: object
      additionalProperties: false
      required: [date, start_hour, duration_h, plan]
      properties:
        date: {type: string, pattern: "^[0-9]{4}-[0-9]{2}-[0-9]{2}$"}
        start_hour: {type: integer, minimum: 0, maximum: 23}
        duration_h: {type: integer, minimum: 1}
        plan: {type: string}
  hours_table: {$ref: "#/$defs/path"}
  hours_subset:
    anyOf:
      - {type: "null"}
      - {type: array, minItems: 1, uniqueItems: true, items: {type: string}}
    default: null
  calibration_event: {type: string, default: E}
  validation_event: {type: string, default: B}
  catalog:
    type: object
    additionalProperties: false
    required: [size, factors]
    properties:
      size: {type: integer, minimum: 1}
      subset:
        anyOf:
          - {type: "null"}
          - {type: array, minItems: 1, uniqueItems: true, items: {type: integer, minimum: 0}}
        default: null
      top_fraction: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.05}
      chunk_size: {type: integer, minimum: 1, default: 6}
      table4_table: {$ref: "#/$defs/path"}
      factors:
        type: array
        minItems: 1
        items:
          type: object
          additionalProperties: false
          required: [name, column, targets, levels]
          properties:
            name: {$ref: "#/$defs/name"}
            column: {enum: [diameter_mm, pretension_kN, curve, hysteresis_pct, z_offset_m]}
            targets:
              anyOf:
                - {enum: [lines, fenders]}
                - {type: array, minItems: 1, uniqueItems: true, items: {type: string}}
            levels:
              type: object
              minProperties: 1
              propertyNames: {$ref: "#/$defs/name"}
              additionalProperties: {$ref: "#/$defs/factor_value"}
      reference:
        type: object
        default: {}
        additionalProperties:
          type: object
          additionalProperties:
            type: object
            additionalProperties: false
            properties:
              diameter_mm: {type: number}
              pretension_kN: {type: number}
              curve: {type: string}
              hysteresis_pct: {type: number}
              z_offset_m: {type: number}
  operability:
    type: object
    additionalProperties: false
    required: [spectral_types_table, plans, motion_limits, classes]
    properties:
      spectral_types_table: {$ref: "#/$defs/path"}
      plans: {type: array, minItems: 1, uniqueItems: true, items: {type: string}}
      sea_level_m: {type: number, default: 1.5}
      wind: {type: boolean, default: false}
      motion_limits:
        type: object
        additionalProperties: false
        required: [surge_m, sway_m, heave_m, roll_deg, pitch_deg, yaw_deg]
        properties:
          surge_m: {$ref: "#/$defs/pos"}
          sway_m: {$ref: "#/$defs/pos"}
          heave_m: {$ref: "#/$defs/pos"}
          roll_deg: {$ref: "#/$defs/pos"}
          pitch_deg: {$ref: "#/$defs/pos"}
          yaw_deg: {$ref: "#/$defs/pos"}
      classes:
        type: array
        minItems: 1
        items:
          type: object
          additionalProperties: false
          required: [name, lower_pct, upper_pct]
          properties:
            name: {type: string}
            lower_pct: {$ref: "#/$defs/nonneg"}
            upper_pct: {anyOf: [{type: "null"}, {$ref: "#/$defs/pos"}]}
  diagnosis:
    description: settings of the diagnose stage (mooredsim.diagnosis.run.DEFAULTS)
    type: object
    additionalProperties: false
    default: {}
    properties:
      n_seeds: {type: integer, minimum: 2, default: 6}
      alpha: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.01}
      segment_s: {anyOf: [{type: "null"}, {type: number, exclusiveMinimum: 0}], default: null}
      calibrate: {type: boolean, default: true}
      max_evals: {type: integer, minimum: 1, default: 8}
      max_evals_shape: {type: integer, minimum: 0, default: 12}
      candidates: {anyOf: [{type: "null"}, {type: array, items: {type: string}}], default: null}
      sensor:
        description: >-
          the deterministic sensor chain of the diagnosed model when it differs from
          campaign.sensor's (null: campaign.sensor); the instrument's noise is set in
          one place only, campaign.sensor / the manifest / the estimate
        anyOf:
          - {type: "null"}
          - type: object
            additionalProperties: false
            properties:
              gravity_leakage: {type: boolean}
              highpass: {$ref: "#/$defs/highpass"}
              demean:
                type: array
                items: {enum: [surge, sway, heave, roll, pitch, yaw, acc_x, acc_y, acc_z]}
              g_m_s2: {type: number, exclusiveMinimum: 0}
        default: null
      catalog_config_id: {anyOf: [{type: "null"}, {type: integer, minimum: 0}], default: null}
      min_duration_s: {anyOf: [{type: "null"}, {type: number, exclusiveMinimum: 0}], default: null}
      separation:
        description: step 4 of the ranking, the top candidate against the runner-up (docs/diagnosis.md)
        type: object
        additionalProperties: false
        default: {}
        properties:
          enabled: {type: boolean, default: true}
          alpha: {anyOf: [{type: "null"}, {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}], default: null}
      tie_break:
        description: step 5, calibrate the candidates step 4 cannot separate and compare their errors
        type: object
        additionalProperties: false
        default: {}
        properties:
          method: {enum: [calibrate, none], default: calibrate}
          max_candidates: {type: integer, minimum: 2, maximum: 3, default: 2}
          max_evals: {type: integer, minimum: 1, default: 4}
          seeds: {type: integer, minimum: 3, default: 3}
          confirm_share: {anyOf: [{type: "null"}, {type: number, exclusiveMinimum: 0, maximum: 1}], default: 0.8}
  campaign:
    type: object
    additionalProperties: false
    required: [source]
    properties:
      source: {$ref: "#/$defs/path"}
      truth_file: {anyOf: [{type: "null"}, {$ref: "#/$defs/path"}], default: config/truth.yaml}
      protocol: {enum: [full, paper], default: full}
      max_gap_s: {type: number, exclusiveMinimum: 0, default: 2.0}
      min_duration_s: {type: number, exclusiveMinimum: 0, default: 3000.0}
      accept_warnings:
        description: >-
          true to run on a measured campaign whose warnings are not accepted one by one in its
          manifest (errors always stop the run)
        type: boolean
        default: false
      check_hours:
        description: hours on which the campaign stage measures how much the hidden effects lower the skill
        anyOf: [{type: "null"}, {type: array, items: {type: string}}]
        default: null
      sensor:
        description: the instrument chain applied to model output before comparison (deterministic part)
        type: object
        additionalProperties: false
        default: {}
        properties:
          gravity_leakage: {type: boolean, default: false}
          highpass: {$ref: "#/$defs/highpass"}
          noise_density:
            description: datasheet white-noise density per channel, channel units /sqrt(Hz) (m, rad, m/s2)
            allOf: [{$ref: "#/$defs/channel_table"}]
            default: {}
          drift_density:
            description: datasheet random-walk drift per channel, channel units /sqrt(s)
            allOf: [{$ref: "#/$defs/channel_table"}]
            default: {}
          noise_estimate:
            description: estimate of the white-noise density from the records' flat high-frequency floor
            type: object
            additionalProperties: false
            default: {}
            properties:
              enabled: {type: boolean, default: true}
              f_lo_hz: {anyOf: [{type: "null"}, {$ref: "#/$defs/pos"}], default: null}
              f_hi_hz: {anyOf: [{type: "null"}, {$ref: "#/$defs/pos"}], default: null}
          demean:
            type: array
            items: {enum: [surge, sway, heave, roll, pitch, yaw, acc_x, acc_y, acc_z]}
          g_m_s2: {type: number, exclusiveMinimum: 0}
