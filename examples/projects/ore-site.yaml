# The bundled crushed ore (examples/materials/ore.yaml) with the low-noise slice repose test of
# the project examples (examples/projects/*.yaml): 1500 particles poured onto a raised strip in
# a slice periodic along the ridge, 6 particle diameters long, ~23 s per test on one core; its
# seed-to-seed scatter is 0.61 deg (6 seeds, wheelloader.calibration.demo). Over the calibration
# box below this test gave 48-57 deg (10 Latin-hypercube and search runs of the demo project): a
# measured angle outside that range cannot be met by these particles. SI units throughout.
#
# Particle size and stiffness are chosen so one repose test runs in seconds to minutes on
# 2 cores: real ore is stiffer (G ~ 1e9-1e10 Pa) but the repose angle is nearly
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
  method: slice_pedestal_pour
  count: 1500
  slice_length_diameters: 6.0
  rest_time_s: 0.25
  max_time_s: 3.0
  n_sectors: 8
bulk_density_test:
  container_diameters: 10.0   # container side in particle diameters
  fill_height_ratio: 0.8
calibration:
  method: bayes
  seed_scatter_deg: 0.61      # measured: 6 seeds of the slice test at one parameter set
  bounds:
    restitution: [0.2, 0.8]
    static_friction: [0.2, 1.0]
    rolling_friction: [0.02, 0.4]
