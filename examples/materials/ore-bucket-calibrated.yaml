# The bundled crushed ore calibrated on both stages: the static calibration of `wheelloader demo`
# (repose angle, see ore-calibrated.yaml) and the mechanical calibration of its particle-bucket
# interaction to the paper's measured 5 t shovel force, 160 kN, by the paper's 3^3 full factorial
# on the DEM (27 standard S1 passes, s = 5; 156.4 kN reached):
#   wheelloader calibrate mechanical examples/materials/ore-calibrated.yaml --class 5t \
#       --shovel-force-kn 160 --method factorial --out out/factorial5t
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
bucket:
  restitution: 0.8
  static_friction: 0.6
  rolling_friction: 0.3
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
bucket_calibrated:
  method: factorial
  targets:
    peak_shovel_force_N: 160000.0
  simulated:
    peak_shovel_force_N: 156356.37533362748
  dem_runs: 27
  converged: true
  consistent_ranges:
    bucket_restitution:
    - 0.8
    - 0.8
    bucket_static_friction:
    - 0.6
    - 0.6
    bucket_rolling_friction:
    - 0.3
    - 0.3
  note: 'the paper''s 3^3 full factorial on the 5 t class''s standard S1 pass (s =
    5): the closest run, 156.4 kN against the measured 160 kN (-2.3 %, tolerance 3
    %); the only run within tolerance, the top of a +-8 kN run-to-run scatter at a
    bucket static friction of 0.6'
  tolerances:
    peak_shovel_force_N: 4800.0
  bounds:
    bucket_restitution:
    - 0.2
    - 0.8
    bucket_static_friction:
    - 0.2
    - 1.0
    bucket_rolling_friction:
    - 0.01
    - 0.3
  runs:
  - bucket_restitution: 0.2
    bucket_static_friction: 0.2
    bucket_rolling_friction: 0.01
    peak_shovel_force_N: 84033.2503951838
  - bucket_restitution: 0.2
    bucket_static_friction: 0.2
    bucket_rolling_friction: 0.155
    peak_shovel_force_N: 83054.23234069784
  - bucket_restitution: 0.2
    bucket_static_friction: 0.2
    bucket_rolling_friction: 0.3
    peak_shovel_force_N: 73522.79791235627
  - bucket_restitution: 0.2
    bucket_static_friction: 0.6000000000000001
    bucket_rolling_friction: 0.01
    peak_shovel_force_N: 152256.39087008394
  - bucket_restitution: 0.2
    bucket_static_friction: 0.6000000000000001
    bucket_rolling_friction: 0.155
    peak_shovel_force_N: 140291.47142959482
  - bucket_restitution: 0.2
    bucket_static_friction: 0.6000000000000001
    bucket_rolling_friction: 0.3
    peak_shovel_force_N: 144453.40847894832
  - bucket_restitution: 0.2
    bucket_static_friction: 1.0
    bucket_rolling_friction: 0.01
    peak_shovel_force_N: 104582.95401216269
  - bucket_restitution: 0.2
    bucket_static_friction: 1.0
    bucket_rolling_friction: 0.155
    peak_shovel_force_N: 111213.17053871775
  - bucket_restitution: 0.2
    bucket_static_friction: 1.0
    bucket_rolling_friction: 0.3
    peak_shovel_force_N: 112267.33490588299
  - bucket_restitution: 0.5
    bucket_static_friction: 0.2
    bucket_rolling_friction: 0.01
    peak_shovel_force_N: 83007.80746201324
  - bucket_restitution: 0.5
    bucket_static_friction: 0.2
    bucket_rolling_friction: 0.155
    peak_shovel_force_N: 78519.00977221601
  - bucket_restitution: 0.5
    bucket_static_friction: 0.2
    bucket_rolling_friction: 0.3
    peak_shovel_force_N: 88641.62710734541
  - bucket_restitution: 0.5
    bucket_static_friction: 0.6000000000000001
    bucket_rolling_friction: 0.01
    peak_shovel_force_N: 120777.98719984914
  - bucket_restitution: 0.5
    bucket_static_friction: 0.6000000000000001
    bucket_rolling_friction: 0.155
    peak_shovel_force_N: 148071.9800687631
  - bucket_restitution: 0.5
    bucket_static_friction: 0.6000000000000001
    bucket_rolling_friction: 0.3
    peak_shovel_force_N: 146611.4814990218
  - bucket_restitution: 0.5
    bucket_static_friction: 1.0
    bucket_rolling_friction: 0.01
    peak_shovel_force_N: 109141.50076734561
  - bucket_restitution: 0.5
    bucket_static_friction: 1.0
    bucket_rolling_friction: 0.155
    peak_shovel_force_N: 126466.19256098951
  - bucket_restitution: 0.5
    bucket_static_friction: 1.0
    bucket_rolling_friction: 0.3
    peak_shovel_force_N: 129554.61288952538
  - bucket_restitution: 0.8
    bucket_static_friction: 0.2
    bucket_rolling_friction: 0.01
    peak_shovel_force_N: 81020.12613909594
  - bucket_restitution: 0.8
    bucket_static_friction: 0.2
    bucket_rolling_friction: 0.155
    peak_shovel_force_N: 82281.20139993314
  - bucket_restitution: 0.8
    bucket_static_friction: 0.2
    bucket_rolling_friction: 0.3
    peak_shovel_force_N: 80976.25600140267
  - bucket_restitution: 0.8
    bucket_static_friction: 0.6000000000000001
    bucket_rolling_friction: 0.01
    peak_shovel_force_N: 143309.43520531364
  - bucket_restitution: 0.8
    bucket_static_friction: 0.6000000000000001
    bucket_rolling_friction: 0.155
    peak_shovel_force_N: 142586.60803617872
  - bucket_restitution: 0.8
    bucket_static_friction: 0.6000000000000001
    bucket_rolling_friction: 0.3
    peak_shovel_force_N: 156356.37533362748
  - bucket_restitution: 0.8
    bucket_static_friction: 1.0
    bucket_rolling_friction: 0.01
    peak_shovel_force_N: 124486.96487507696
  - bucket_restitution: 0.8
    bucket_static_friction: 1.0
    bucket_rolling_friction: 0.155
    peak_shovel_force_N: 126648.88270541078
  - bucket_restitution: 0.8
    bucket_static_friction: 1.0
    bucket_rolling_friction: 0.3
    peak_shovel_force_N: 111532.74538717084
