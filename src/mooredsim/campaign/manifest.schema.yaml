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
