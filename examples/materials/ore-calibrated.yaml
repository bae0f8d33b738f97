# The bundled crushed ore after the static calibration of `wheelloader demo` (its calibration
# stage: the Bayesian repose-angle calibration on the slice pedestal-pour test, 1500 particles),
# the input of the mechanical calibration:
#   wheelloader calibrate mechanical examples/materials/ore-calibrated.yaml --class 5t \
#       --shovel-force-kn 160 --method bayes --budget 12 --out out/mechanical5t
# SI units throughout.
name: crushed-ore
description: crushed ore, 12-19 mm triple-sphere particles, reduced shear modulus
  for speed
particle:
  shape: triple_sphere
  sphere_radius_m: 0.005
  spacing: 0.7
  scale_low: 0.9
  scale_high: 1.1
material:
  density_kg_m3: 3200.0
  poisson_ratio: 0.25
  shear_modulus_pa: 10000000.0
interaction:
  restitution: 0.6232792000891035
  static_friction: 0.6944930043135786
  rolling_friction: 0.06030652460744145
  rolling_model: edem_standard
wall:
  restitution: 0.5
  static_friction: 0.5
  rolling_friction: 0.05
  rolling_model: edem_standard
  density_kg_m3: 7850.0
  poisson_ratio: 0.3
  shear_modulus_pa: 70000000000.0
bucket: null
repose_test:
  method: lifted_cylinder
  count: 600
  lift_speed_m_s: 0.05
  aspect: 1.5
  rest_time_s: 0.4
  max_time_s: 6.0
  n_sectors: 8
  slice_length_diameters: 12.0
  replicates: 1
bulk_density_test:
  container_diameters: 10.0
  fill_height_ratio: 0.8
calibration:
  bounds:
    restitution:
    - 0.2
    - 0.8
    static_friction:
    - 0.2
    - 1.0
    rolling_friction:
    - 0.02
    - 0.4
  method: bayes
  seed_scatter_deg: null
  explore_runs: 0
calibrated:
  method: bayes
  targets:
    repose_angle_deg: 51.38765779277681
  simulated:
    repose_angle_deg: 50.62429836620452
  dem_runs: 7
  converged: true
  consistent_ranges:
    restitution:
    - 0.20006334260106087
    - 0.7997367177158594
    static_friction:
    - 0.2000467583537102
    - 0.9997040286660195
    rolling_friction:
    - 0.020075545459985734
    - 0.39972413541749124
  note: 'repose_angle_deg alone cannot identify 3 parameters: 63% of the search box
    is consistent with the target(s) (ranges: restitution 0.2-0.8; static_friction
    0.2-1; rolling_friction 0.0201-0.4). 6 Latin-hypercube runs + 0 expected-improvement
    runs; result: the GP inversion, verified by one run; GP seed scatter 0.49 for
    repose_angle_deg (known scatter 0.61 for repose_angle_deg; the fit is kept >=
    0.71 x it)'
  tolerances:
    repose_angle_deg: 1.0
  bounds:
    restitution:
    - 0.2
    - 0.8
    static_friction:
    - 0.2
    - 1.0
    rolling_friction:
    - 0.02
    - 0.4
  runs:
  - restitution: 0.2943322757969398
    static_friction: 0.4908110618126428
    rolling_friction: 0.10091830271884439
    repose_angle_deg: 52.0929905683575
  - restitution: 0.6320752643132903
    static_friction: 0.7527099017479917
    rolling_friction: 0.0759458888519685
    repose_angle_deg: 51.72494012586809
  - restitution: 0.3057062447117121
    static_friction: 0.9108836314489064
    rolling_friction: 0.272889076268382
    repose_angle_deg: 56.16740904250061
  - restitution: 0.5491250440700214
    static_friction: 0.676936484998004
    rolling_friction: 0.35895758715280546
    repose_angle_deg: 56.03042851852848
  - restitution: 0.7089134791845269
    static_friction: 0.34382779585748907
    rolling_friction: 0.2043016406089233
    repose_angle_deg: 52.21911707697445
  - restitution: 0.4874396914567307
    static_friction: 0.2911550463486003
    rolling_friction: 0.319649207696067
    repose_angle_deg: 52.71122359494202
  - restitution: 0.6232792000891035
    static_friction: 0.6944930043135786
    rolling_friction: 0.06030652460744145
    repose_angle_deg: 50.62429836620452
bucket_calibrated: null
