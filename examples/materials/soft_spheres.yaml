# Cheap test material for the DEM-based calibration checks (tests/calibration): plain spheres,
# r = 5 mm, with a soft shear modulus (G = 1e6 Pa, time step about 1.7e-4 s) so a 1000-sphere
# lifted-cylinder test costs about 4 s on one core. The repose angle is nearly insensitive to
# the shear modulus (Zhou et al., Phys. Rev. E 64 (2001) 021301); spheres rely on rolling
# friction for their angle. SI units throughout.
#
# Seed-to-seed scatter of one pile (lifted cylinder, measured 2026-12-13, engine 8132c7c):
# about 1.7 deg standard deviation at 1500 spheres and 1.3 deg at 4000, nearly independent of the
# lift speed; `replicates` averages independent piles (standard error = scatter / sqrt(n)).
name: soft-spheres
description: soft 10 mm spheres for fast DEM calibration tests (not a real material)
particle:
  shape: sphere
  sphere_radius_m: 0.005
  scale_low: 0.9              # radii uniform in [0.9, 1.1] x 5 mm (no crystallisation)
  scale_high: 1.1
material:
  density_kg_m3: 2500.0
  poisson_ratio: 0.25
  shear_modulus_pa: 1.0e6
interaction:
  restitution: 0.5
  static_friction: 0.5
  rolling_friction: 0.1
  rolling_model: edem_standard
wall:
  density_kg_m3: 7850.0
  poisson_ratio: 0.3
  shear_modulus_pa: 7.0e10
  restitution: 0.5
  static_friction: 0.5
  rolling_friction: 0.05
repose_test:
  method: lifted_cylinder
  count: 1000
  lift_speed_m_s: 0.25
  aspect: 1.0
  rest_time_s: 0.4
  max_time_s: 6.0
  n_sectors: 8
  replicates: 1
bulk_density_test:
  container_diameters: 12.0
  fill_height_ratio: 0.8
calibration:
  method: bayes
  bounds:
    restitution: [0.2, 0.8]
    static_friction: [0.2, 1.0]
    rolling_friction: [0.02, 0.4]
