# Loader class 5t: 5 t class, LiuGong 856 / 856III (paper)
# Machine frame: origin on the ground below the front-axle centre, x forward, z up [m].
# Hard points are in the reference pose (boom lowest, bucket floor level). SI units.
# provenance: 'source: ...' = public figure (cited), 'designed' = examples/bucket/design_catalog.py
name: 5t
description: 5 t class, LiuGong 856 / 856III (paper)
vehicle:
  rated_load: 5000.0
  operating_weight: 18452.0
  spec_capacity: 3.0
  wheelbase: 3.25
  tyre_size: 23.5R25
  tyre_rolling_radius: 0.757
  cg:
  - -1.788
  - 1.211
  carry_hinge_height: 0.891
  breakout_rating: 160000.0
  dump_clearance_rating: 3.1
bucket:
  inner_width: 2.88
  floor_length: 1.1407
  back_wall_height: 0.990065
  back_wall_angle_deg: 10.0
  heel_radius: 0.346523
  lip_angle_deg: 30.0
  spill_guard_height: 0.247516
  spill_guard_angle_deg: 35.0
  side_plate_cutback: 0.0
  plate_thickness: 0.02
  hinge_above_floor: 0.297019
  hinge_behind_corner: 0.297019
  teeth_count: 0
  tooth_length: 0.15
  density: 7850.0
linkage:
  boom_pivot:
  - -1.18293
  - 2.16597
  lift_cylinder_base:
  - -0.35781
  - 0.28257
  tilt_cylinder_base:
  - -0.88116
  - 1.76113
  lift_cylinder_rod:
  - -0.33256
  - 1.92241
  rocker_pivot:
  - 1.09561
  - 1.80608
  bucket_hinge:
  - 1.35114
  - 0.31702
  tilt_cylinder_rod:
  - 0.09148
  - 3.04485
  rocker_link:
  - 0.88482
  - 0.47523
  bucket_link:
  - 1.29293
  - 0.72918
  lift_cylinder:
    bore: 0.158
    rod: 0.089
    stroke: 1.0709
    count: 2
    relief_pressure: 18000000.0
    mass: 213.5
    closed_length: 1.640034
  tilt_cylinder:
    bore: 0.167
    rod: 0.108
    closed_length: 1.3959
    stroke: 0.6393
    count: 1
    relief_pressure: 18000000.0
    mass: 291.1
  boom_mass: 1843.9
  rocker_mass: 368.8
  link_mass: 58.2
provenance:
  vehicle.rated_load: 'source: LiuGong 856 rated load 5000 kg (LiuGong specification sheet)'
  vehicle.operating_weight: 'source: LiuGong 856III operating weight 18 452 kg (LiuGong
    specification sheet)'
  vehicle.spec_capacity: 'source: LiuGong 856 bucket 3.0 m3 (LiuGong specification sheet)'
  vehicle.wheelbase: 'source: LiuGong 856III wheelbase 3.25 m (LiuGong specification sheet)'
  vehicle.tyre_size: 'source: LiuGong 856III tyres 23.5R25 (LiuGong specification sheet)'
  vehicle.tyre_rolling_radius: designed
  vehicle.cg: designed
  vehicle.carry_hinge_height: designed
  vehicle.breakout_rating: 'source: LiuGong 856 / 856III breakout force 160 kN (LiuGong
    specification sheet)'
  vehicle.dump_clearance_rating: 'source: LiuGong 856 dump height 3.10 m (LiuGong
    specification sheet)'
  bucket.inner_width: 'source: paper, 5 t loader bucket width B = 2.88 m (Applied
    Sciences 2024, section 3)'
  bucket.floor_length: 'source: paper, 5 t loader bucket depth L1 = 1.1407 m (Applied
    Sciences 2024, section 3)'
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
