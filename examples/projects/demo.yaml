# The `make demo` project: a whole design job small enough for 10 minutes on 2 cores.
#
#   wheelloader run examples/projects/demo.yaml --out out
#
# Crushed ore measured on site (angle of repose), the static calibration on the DEM (a small
# Bayesian search, its first batch of repose tests on both cores), the shovel force of two
# classes in a coarse pile (s = 12), the coupled pass of the 35 t loader in the same pile, and
# the power matching of its four wheel motors against that pass. Paths are relative to this
# file; units SI, angles in degrees (docs/project.md describes every field).
name: wheelloader demo - crushed ore, 5 t and 35 t
material:
  file: ore-site.yaml            # the bundled ore with the slice repose test
  repose_angle_deg: 52.0         # measured angle of repose [deg] (slice test)
static_calibration:
  method: bayes
  budget: 9                      # 8 Latin-hypercube tests on both cores + 1 verification [1]
  tolerance_deg: 1.0             # 1.6 x the test's seed scatter of 0.61 deg
table:
  classes: [5t, 35t]
  scale: 12.0                    # coarse-graining factor of the piles [1]
cosimulation:
  class: 35t                     # the class with a drivetrain
  strategies: [slip-control]
drivetrain:
  vehicle: 35t                   # the bundled 35 t electric loader (or a vehicle YAML)
run:
  compute: [static_calibration, shovel_table, cosimulation, power_matching]
  workers: 2                     # sweep processes, one DEM thread each [1]
  seed: 0
