# 35 t electric wheel loader (XCMG XC9350 class, diesel-electric, four wheel motors),
# the machine of section 6 of "Research on Shovel-Force Prediction and Power-Matching
# Optimization of a Large-Tonnage Electric Wheel Loader" (Applied Sciences, 2024).
# `machine: 35t` takes the masses and the geometry (operating weight, wheelbase, centre of
# gravity, tyre radius, payload and shovel points, bucket B and L1) from the bucket catalog's
# 35 t class, so the shoveling simulation and the drivetrain see one machine; this file adds
# the drive train. Public XC9350 specifications were not found, so most values are DESIGNED,
# scaled from the LiuGong 856III (5 t class, public specification sheet). Every value's origin
# is in `sources` below (the class's figures are sourced by the catalog). The motors are an
# initial design; the matched ratings come from `wheelloader power match`.
name: "35 t EWL (XC9350 class)"
machine: 35t
shovel_vertical_fraction: 0.2
first_gear_speed: 1.94
first_gear_acceleration: 1.0
top_speed: 6.0
gradeability: 0.25
ground: broken_rock
tyre:
  wheel_inertia: 6000.0
  slip_regularisation_speed: 0.05
reducer:
  ratio: 60.0
  efficiency: 0.95
front_motor:
  peak_torque: 8000.0
  rated_power: 250000.0
  max_speed: 251.0
  rotor_inertia: 1.2
  copper_loss_fraction: 0.04
  speed_loss_fraction: 0.02
  constant_loss_fraction: 0.005
rear_motor:
  peak_torque: 4500.0
  rated_power: 180000.0
  max_speed: 251.0
  rotor_inertia: 1.0
  copper_loss_fraction: 0.04
  speed_loss_fraction: 0.02
  constant_loss_fraction: 0.005
inverter:
  efficiency: 0.97
generator:
  efficiency: 0.95
engine:
  torque_curve_rpm: [800.0, 1000.0, 1300.0, 1600.0, 1800.0, 2000.0, 2100.0]
  torque_curve_Nm: [4800.0, 6000.0, 6700.0, 6300.0, 5592.0, 4500.0, 0.0]
  operating_speed_rpm: 1800.0
pump:
  rated_power: 400000.0
  motor_efficiency: 0.94
  hydraulic_efficiency: 0.75
  working_device_mass: 20000.0
sources:
  name: "source: paper section 6 (35 t EWL, XCMG prototype)"
  shovel_vertical_fraction: "designed: downward component of the pile reaction on the bucket floor (paper section 4, F2 + F3), 20 % of the horizontal force"
  first_gear_speed: "designed: 7 km/h, the usual first-gear speed of large loaders"
  first_gear_acceleration: "designed: VCU pick-up ramp, first-gear speed in about 2 s"
  top_speed: "designed: 21.6 km/h"
  gradeability: "designed: 25 % grade, loaded, at low speed"
  ground: "designed: quarry floor of dry crushed rock"
  tyre.wheel_inertia: "designed: about 5 t of rim + tyre with a 1.1 m radius of gyration"
  tyre.slip_regularisation_speed: "designed: 5 cm/s slip floor (numerics, see tyre.py)"
  reducer.ratio: "designed: max motor speed 251 rad/s at the 6 m/s top speed with the 1.435 m rolling radius (251 x 1.435 / 6 = 60.0)"
  reducer.efficiency: "designed: two-stage planetary hub reducer"
  front_motor.peak_torque: "designed: initial design, front axle able to carry ~80 % of the empirical shovel force (re-rated by match_power)"
  front_motor.rated_power: "designed: initial design, re-rated by match_power"
  front_motor.max_speed: "designed: 2400 rpm"
  front_motor.rotor_inertia: "designed"
  front_motor.copper_loss_fraction: "designed: 4 % of rated power at peak torque"
  front_motor.speed_loss_fraction: "designed: 2 % of rated power at max speed"
  front_motor.constant_loss_fraction: "designed: 0.5 % of rated power"
  rear_motor.peak_torque: "designed: initial design, rear axle able to carry half the no-load first-gear tractive effort with margin (re-rated by match_power)"
  rear_motor.rated_power: "designed: initial design, re-rated by match_power"
  rear_motor.max_speed: "designed: 2400 rpm"
  rear_motor.rotor_inertia: "designed"
  rear_motor.copper_loss_fraction: "designed: 4 % of rated power at peak torque"
  rear_motor.speed_loss_fraction: "designed: 2 % of rated power at max speed"
  rear_motor.constant_loss_fraction: "designed: 0.5 % of rated power"
  inverter.efficiency: "designed: IGBT traction inverter"
  generator.efficiency: "designed: synchronous generator + rectifier"
  engine.torque_curve_rpm: "designed: 1800 rpm genset diesel"
  engine.torque_curve_Nm: "designed: 1054 kW at 1800 rpm = XC9260BEWL's 1050 hp (783 kW, XCMG product data) x 35 t / 26 t"
  engine.operating_speed_rpm: "designed: governed genset speed"
  pump.rated_power: "designed"
  pump.motor_efficiency: "designed"
  pump.hydraulic_efficiency: "designed: pump, valves and cylinders"
  pump.working_device_mass: "designed: effective lifted mass of boom, linkage and bucket"
