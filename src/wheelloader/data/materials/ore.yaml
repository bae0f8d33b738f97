# Crushed ore of "triple-sphere" particles (the paper's particle shape, its section 5),
# the worked example of `wheelloader calibrate bulk`. SI units throughout.
#
#   wheelloader calibrate repose examples/materials/ore.yaml            # one repose test
#   wheelloader calibrate bulk examples/materials/ore.yaml --repose-angle 38 \
#       --bulk-density 1850 --method bayes --budget 16 --out out/ore
#
# Particle size and stiffness are chosen so one repose test (600 particles) runs in
# minutes on 2 cores: real ore is stiffer (G ~ 1e9-1e10 Pa) but the repose angle is nearly
# insensitive to the shear modulus (Zhou et al., Phys. Rev. E 64 (2001) 021301), which is
# why DEM calibrations use a reduced one; the time step scales with 1/sqrt(G).
name: crushed-ore
description: crushed ore, 12-19 mm triple-sphere particles, reduced shear modulus for speed
particle:
  shape: triple_sphere
  sphere_radius_m: 0.005      # each of the three spheres
  spacing: 0.7                # centre distance / sphere radius: 3.4 R long, 2 R wide
  scale_low: 0.9              # size scale factors, uniform in [low, high]
  scale_high: 1.1
material:
  density_kg_m3: 3200.0       # particle (solid) density; calibrated from the bulk density
  poisson_ratio: 0.25
  shear_modulus_pa: 1.0e7
interaction:                  # particle-particle, EDEM interaction-table meaning
  restitution: 0.5
  static_friction: 0.5
  rolling_friction: 0.1
  rolling_model: edem_standard  # EDEM's default rolling model (own radius, own spin)
wall:                         # steel plate, cylinder and containers
  density_kg_m3: 7850.0
  poisson_ratio: 0.3
  shear_modulus_pa: 7.0e10
  restitution: 0.5
  static_friction: 0.5
  rolling_friction: 0.05
repose_test:
  method: lifted_cylinder
  count: 600
  lift_speed_m_s: 0.05
  aspect: 1.5                 # settled fill height / cylinder diameter
  rest_time_s: 0.4
  max_time_s: 6.0
  n_sectors: 8
bulk_density_test:
  container_diameters: 10.0   # container side in particle diameters
  fill_height_ratio: 0.8
calibration:
  method: bayes
  bounds:
    restitution: [0.2, 0.8]
    static_friction: [0.2, 1.0]
    rolling_friction: [0.02, 0.4]
