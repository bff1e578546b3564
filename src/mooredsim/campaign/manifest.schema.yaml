# JSON Schema (draft 2020-12, written in YAML) of a campaign's manifest.yaml.
# Documentation: docs/measurements.md.  Checked by mooredsim.campaign.load.
$schema: "https://json-schema.org/draft/2020-12/schema"
title: mooredsim measurement-campaign manifest
type: object
required: [format_version, ship, berth, sensor, channels, time_zone, provenance]
additionalProperties: false
properties:
  format_version:
    description: version of this format; 1
    const: 1
  ship:
    type: object
    required: [name]
    properties:
      name: {type: string, minLength: 1}
      imo: {type: [string, integer]}
      lpp_m:
        description: length between perpendiculars, m; sharpens the surge/sway plausibility bound (0.1 Lpp)
        type: number
        exclusiveMinimum: 0
  berth:
    type: object
    required: [name]
    properties:
      name: {type: string, minLength: 1}
      port: {type: string}
  sensor:
    type: object
    required: [position_ship_m, sampling_rate_hz]
    properties:
      model: {type: string, description: make and model of the IMU / motion reference unit}
      position_ship_m:
        description: >-
          sensor position in the ship-fixed frame, m: x from midship (Lpp/2), positive
          forward; y from the centreline, positive to port; z from the baseline (keel),
          positive up
        type: object
        required: [x, y, z]
        additionalProperties: false
        properties:
          x: {type: number}
          y: {type: number}
          z: {type: number}
      sampling_rate_hz:
        description: sampling rate of the motion files, Hz (any rate; resampled on load)
        type: number
        exclusiveMinimum: 0
      gravity_compensated:
        description: true when the accelerations have gravity removed in the earth vertical (no leakage through roll and pitch)
        type: boolean
      heave_highpass_corner_period_s:
        description: corner period of the instrument's heave high-pass filter, s, if known
        type: number
        exclusiveMinimum: 0
      noise_density:
        description: >-
          the instrument's white-noise density per channel, SI channel units per sqrt(Hz)
          (m, rad, m/s2), from its calibration (Allan variance, IEEE Std 952 / 1293)
        $ref: "#/$defs/channel_table"
      drift_density:
        description: the instrument's random-walk drift per channel, SI channel units per sqrt(s)
        $ref: "#/$defs/channel_table"
  channels:
    description: every column of the motion files with the units it is given in
    type: array
    minItems: 10
    items:
      type: object
      required: [column, units]
      additionalProperties: false
      properties:
        column: {type: string}
        units: {type: string}
        description: {type: string}
  time_zone:
    description: IANA time zone of forcing.csv start_time values without an offset, e.g. UTC or Atlantic/Canary
    type: string
    minLength: 1
  provenance:
    description: free text - who measured, instrument, processing (how displacements were computed), licence
    type: string
    minLength: 1
  forcing_file:
    description: name of the hourly forcing table, default forcing.csv
    type: string
  start_time_format:
    description: >-
      format of forcing.csv start_time when it is not ISO 8601: a strptime format every
      cell must match exactly (e.g. '%d/%m/%Y %H:%M' for 04/02/2020 17:00 = 4 February),
      or unix_epoch_s (seconds since 1970-01-01 UTC)
    type: string
    minLength: 1
  time_s_reference:
    description: >-
      what time_s of the motion files counts from: hour_start (default, seconds from the
      hour's start_time) or unix_epoch (Unix time in s; the hour's start_time is subtracted)
    enum: [hour_start, unix_epoch]
  accept:
    description: >-
      warnings accepted for use, each with the reason; a warning not matched here makes
      check-campaign and the workflow's configuration check fail
    type: array
    items:
      type: object
      required: [check, reason]
      additionalProperties: false
      properties:
        check:
          description: the check named in the warning
          enum: [implausible_magnitude, displacement_scale, acc_offset, flat_line, clipping, held_samples,
                 time_range, time_jitter]
        file: {type: string, minLength: 1, description: "motion file (glob pattern, e.g. motions/E*.csv); default all"}
        column: {type: string, minLength: 1, description: "channel; default all"}
        reason: {type: string, minLength: 1, description: why the data are right as they are}
$defs:
  channel_table:
    type: object
    additionalProperties: false
    properties:
      surge: {type: number, minimum: 0}
      sway: {type: number, minimum: 0}
      heave: {type: number, minimum: 0}
      roll: {type: number, minimum: 0}
      pitch: {type: number, minimum: 0}
      yaw: {type: number, minimum: 0}
      acc_x: {type: number, minimum: 0}
      acc_y: {type: number, minimum: 0}
      acc_z: {type: number, minimum: 0}
