# The full job: all seven classes, the bulk density and the angle of repose of the ore, the
# Bayesian static calibration and, beside it, the paper's own sequence (screening, 4^3 factorial,
# BP inverse), the mechanical calibration on the paper's 5 t measurement (160 kN), the 35 t
# co-simulation with every torque strategy, and the power matching (README: expected wall time).
#
#   wheelloader run examples/projects/full.yaml --out out/full
#
name: wheelloader full job - crushed ore, 3-35 t
material:
  file: ore-site.yaml
  repose_angle_deg: 52.0          # measured angle of repose [deg] (slice test)
  bulk_density_kg_m3: 1850.0      # measured bulk density [kg/m^3]
static_calibration:
  method: bayes
  budget: 16
  tolerance_deg: 1.0
mechanical:
  class: 5t
  shovel_force_N: 160000.0        # the paper's measured 5 t shovel force [N]
  method: bayes
  budget: 12
  scale: 5.0
table:
  classes: [3t, 5t, 7t, 9t, 12t, 15t, 35t]
  scale: 5.0
cosimulation:
  class: 35t
  strategies: [equal, fixed, load, slip-control]
drivetrain:
  vehicle: 35t
paper_calibration:
  levels: 4                       # the paper's 4^3 = 64-run factorial
  center_points: 3
run:
  compute: [static_calibration, paper_calibration, mechanical_calibration, shovel_table, cosimulation,
            power_matching]
  seed: 0
