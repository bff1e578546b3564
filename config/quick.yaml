# mooredsim quick overlay: a tiny version of the study case for a first run and for
# end-to-end tests: every stage of the DAG, 37 jobs (`snakemake -n --configfile
# config/quick.yaml`), 5-10 min on 2 cores.  Merged on top of config.yaml:
#   snakemake <target> --cores 2 --configfile config/quick.yaml
#   mooredsim check-config config/config.yaml config/quick.yaml
# Every key is documented in config/README.md.

results_dir: results_quick      # keep quick results apart from the full run

hydro:                          # coarse hull mesh, fewer frequencies and directions
  mesh:                         # (= mooredsim.hydro.config.COARSE, the hydro stage's test grid)
    panels_length: 24
    panels_girth: 5
    spacing: uniform
    lid_panels_length: null
    lid_panels_width: null
  n_omega: 40
  wave_direction_step_deg: 30.0
  lid_omega_fraction: 0.0

simulation:
  duration_s: 600.0             # 10-min records instead of 3 h
  ramp_s: 60.0
  seeds: [11]                   # one seed instead of three

analysis:
  segment_s: 200.0              # Welch segments that fit three times in 600 s

hours_subset: [E1, E2, B1]      # 2 hours of the calibration event E, 1 of the validation event B

catalog:
  subset: [0, 310, 647]         # first, Table 4 "Opt. 1" (config_id 310), last configuration

diagnosis:                      # fewer model seeds and calibration steps than the default (6, 8)
  n_seeds: 3
  max_evals: 4
  max_evals_shape: 4
