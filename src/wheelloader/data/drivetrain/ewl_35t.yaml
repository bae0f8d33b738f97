# 35 t electric wheel loader (XCMG XC9350 class, diesel-electric, four wheel motors),
# the machine of section 6 of "Research on Shovel-Force Prediction and Power-Matching
# Optimization of a Large-Tonnage Electric Wheel Loader" (Applied Sciences, 2024). Public
# XC9350 specifications were not found, so most values are DESIGNED: scaled from the
# LiuGong 856III (5 t class, public specification sheet) with the mass ratio of the rated loads and
# lengths with the cube root of the mass ratio, s = (129 000 / 18 452)^(1/3) = 1.91.
# Every value's origin is in `sources` below. The motors are an initial design; the
# matched ratings come from `wheelloader power match`.
name: "35 t EWL (XC9350 class)"
empty_mass: 129000.0
rated_payload: 35000.0
wheelbase: 6.2
cog_behind_front_axle: 2.8
cog_height: 2.0
payload_ahead_of_front_axle: 3.0
payload_height: 1.5
shovel_point_ahead_of_front_axle: 3.9
shovel_point_height: 0.4
shovel_vertical_fraction: 0.2
bucket_width: 5.4
bucket_depth: 2.15
first_gear_speed: 1.94
first_gear_acceleration: 1.0
top_speed: 6.0
gradeability: 0.25
ground: broken_rock
tyre:
  rolling_radius: 1.5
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
  empty_mass: "designed: 35 t x 18 452 kg / 5 000 kg (LiuGong 856III operating mass / rated load, specification sheets) = 129 t"
  rated_payload: "source: paper section 6, 35 t rated load (full-load tests with 35 t in the bucket)"
  wheelbase: "designed: LiuGong 856III 3.25 m x s (s = 1.91, cube-root mass scaling)"
  cog_behind_front_axle: "designed: 0.45 wheelbase (empty machine 55 % on the front axle at rest: lift arms and bucket ahead of the front axle, counterweight behind the rear)"
  cog_height: "designed: about 1.0 m on a 5 t loader x s"
  payload_ahead_of_front_axle: "designed: bucket centroid in carry position, about 1.6 m on a 5 t loader x s"
  payload_height: "designed: carry height of the payload centroid"
  shovel_point_ahead_of_front_axle: "designed: cutting edge with the boom down, bucket floor level"
  shovel_point_height: "designed: resultant of the insertion resistance about 1/3 of the bucket height above the floor"
  shovel_vertical_fraction: "designed: downward component of the pile reaction on the bucket floor (paper section 4, F2 + F3), 20 % of the horizontal force"
  bucket_width: "designed: paper's 5 t bucket B = 2.88 m x (20 m^3 / 3 m^3)^(1/3)"
  bucket_depth: "designed: paper's 5 t bucket L1 = 1.1407 m x (20 m^3 / 3 m^3)^(1/3)"
  first_gear_speed: "designed: 7 km/h, the usual first-gear speed of large loaders"
  first_gear_acceleration: "designed: VCU pick-up ramp, first-gear speed in about 2 s"
  top_speed: "designed: 21.6 km/h"
  gradeability: "designed: 25 % grade, loaded, at low speed"
  ground: "designed: quarry floor of dry crushed rock"
  tyre.rolling_radius: "designed: 23.5R25 (5 t class) static radius about 0.78 m x s"
  tyre.wheel_inertia: "designed: about 5 t of rim + tyre with a 1.1 m radius of gyration"
  tyre.slip_regularisation_speed: "designed: 5 cm/s slip floor (numerics, see tyre.py)"
  reducer.ratio: "designed: max motor speed 251 rad/s at the 6 m/s top speed with a 1.5 m radius (251 x 1.5 / 6 = 63, rounded down)"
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
