# Loader class 35t: 35 t class, XCMG XC9350 type electric distributed drive (public specs not found: designed)
# Machine frame: origin on the ground below the front-axle centre, x forward, z up [m].
# Hard points are in the reference pose (boom lowest, bucket floor level). SI units.
# provenance: 'source: ...' = public figure (cited), 'designed' = examples/bucket/design_catalog.py
name: 35t
description: '35 t class, XCMG XC9350 type electric distributed drive (public specs
  not found: designed)'
vehicle:
  rated_load: 35000.0
  operating_weight: 129000.0
  spec_capacity: 20.0
  wheelbase: 6.0
  tyre_size: 45/65R45
  tyre_rolling_radius: 1.435
  cg:
  - -2.7
  - 2.296
  carry_hinge_height: 1.688
bucket:
  inner_width: 5.4
  floor_length: 2.139892
  back_wall_height: 1.875946
  back_wall_angle_deg: 10.0
  heel_radius: 0.656581
  lip_angle_deg: 30.0
  spill_guard_height: 0.468987
  spill_guard_angle_deg: 35.0
  side_plate_cutback: 0.0
  plate_thickness: 0.045
  hinge_above_floor: 0.562784
  hinge_behind_corner: 0.562784
  teeth_count: 0
  tooth_length: 0.15
  density: 7850.0
linkage:
  boom_pivot:
  - -2.24138
  - 4.11111
  lift_cylinder_base:
  - -0.67797
  - 0.5425
  tilt_cylinder_base:
  - -1.66959
  - 3.34404
  lift_cylinder_rod:
  - -0.63013
  - 3.64963
  rocker_pivot:
  - 2.07592
  - 3.42921
  bucket_hinge:
  - 2.5601
  - 0.60778
  tilt_cylinder_rod:
  - 0.17334
  - 5.77639
  rocker_link:
  - 1.67653
  - 0.90756
  bucket_link:
  - 2.4498
  - 1.38874
  lift_cylinder:
    bore: 0.411
    rod: 0.231
    stroke: 2.0291
    count: 2
    relief_pressure: 18000000.0
    mass: 1452.4
    closed_length: 3.107498
  tilt_cylinder:
    bore: 0.437
    rod: 0.283
    closed_length: 2.645
    stroke: 1.2114
    count: 1
    relief_pressure: 18000000.0
    mass: 1980.5
  boom_mass: 12543.4
  rocker_mass: 2508.7
  link_mass: 396.1
provenance:
  vehicle.rated_load: designed
  vehicle.operating_weight: 'designed: 35 t x 18 452 kg / 5 000 kg (LiuGong 856III
    operating mass / rated load, LiuGong product specifications) = 129 t'
  vehicle.spec_capacity: designed
  vehicle.wheelbase: designed
  vehicle.tyre_size: designed
  vehicle.tyre_rolling_radius: designed
  vehicle.cg: 'designed: 0.45 wheelbase behind the front axle, from the paper''s torque-split
    rule (50 % front empty, 70-75 % full load, section 6)'
  vehicle.carry_hinge_height: designed
  bucket.inner_width: designed
  bucket.floor_length: designed
  bucket.back_wall_height: designed
  bucket.back_wall_angle_deg: designed
  bucket.heel_radius: designed
  bucket.lip_angle_deg: designed
  bucket.spill_guard_height: designed
  bucket.spill_guard_angle_deg: designed
  bucket.side_plate_cutback: designed
  bucket.plate_thickness: designed
  bucket.hinge_above_floor: designed
  bucket.hinge_behind_corner: designed
  bucket.teeth_count: designed
  bucket.tooth_length: designed
  bucket.density: designed
  linkage.boom_pivot: designed
  linkage.lift_cylinder_base: designed
  linkage.tilt_cylinder_base: designed
  linkage.lift_cylinder_rod: designed
  linkage.rocker_pivot: designed
  linkage.bucket_hinge: designed
  linkage.tilt_cylinder_rod: designed
  linkage.rocker_link: designed
  linkage.bucket_link: designed
  linkage.lift_cylinder.bore: designed
  linkage.lift_cylinder.rod: designed
  linkage.lift_cylinder.stroke: designed
  linkage.lift_cylinder.count: designed
  linkage.lift_cylinder.relief_pressure: designed
  linkage.lift_cylinder.mass: designed
  linkage.lift_cylinder.closed_length: designed
  linkage.tilt_cylinder.bore: designed
  linkage.tilt_cylinder.rod: designed
  linkage.tilt_cylinder.closed_length: designed
  linkage.tilt_cylinder.stroke: designed
  linkage.tilt_cylinder.count: designed
  linkage.tilt_cylinder.relief_pressure: designed
  linkage.tilt_cylinder.mass: designed
  linkage.boom_mass: designed
  linkage.rocker_mass: designed
  linkage.link_mass: designed
