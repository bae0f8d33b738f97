"""Regenerate the bundled catalog YAML (src/wheelloader/data/bucket/loader_*.yaml).

How the `designed` values were made (the record behind every `designed` mark):

1. The 5 t Z-bar hard points were found by a penalty optimisation (differential
   evolution) of the 5 t linkage: boom lowest with the bucket floor level on the
   ground, tilt-back >= 45 deg at ground and carry, dump >= 50 deg at full lift, bucket
   angle change <= 3 deg over the lift range with the tilt cylinder locked, transmission
   angles >= 25 deg, cylinder closed length >= stroke + 0.35 m, and the LiuGong 856
   dump clearance 3.10 m / reach 1.034 m at 45 deg (LiuGong 856 specification). Result: FIVE_T below.
2. Each bucket is the 5 t profile fitted (wheelloader.bucket.fit_to_capacity) to the
   class's rated capacity and inner width (the 5 t keeps the paper's L1 = 1.1407 m).
3. The linkage of a class is the 5 t linkage scaled by the bucket's profile scale factor
   and shifted vertically so the bucket floor sits on the ground; cylinder bores scale
   with factor^1.5 (forces grow with the payload), masses with factor^3.
4. The 5 t tilt bore comes from the standard series (10 mm steps) that brings the SAE
   J732 breakout closest to LiuGong's 160 kN rating.

Run: ``.venv/bin/python examples/bucket/design_catalog.py`` (writes the YAML files).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import yaml

from wheelloader.bucket import Bucket, BucketDesign, Machine, MachineConfig, fit_to_capacity

OUT = Path(__file__).resolve().parents[2] / "src" / "wheelloader" / "data" / "bucket"

# optimised 5 t hard points (machine frame, m), for the bucket DESIGN_5T_BASE below
_X = [-0.5614, 0.2902, -0.5359, 1.9465, -1.09, 1.7836, 0.9066, 1.829, -0.1076, 3.0802, 0.6937, 0.4848,
      1.1059, 0.7413, -1.3948, 2.1925, 1.1647]
# the optimised linkage is mounted SHIFT_X further forward on the front frame so that the
# bucket racked fully back at the ground clears the front tyres (checked over the stroke grid)
SHIFT_X = 0.20
_X = [v + SHIFT_X if i % 2 == 0 else v for i, v in enumerate(_X)]
FIVE_T = {
    "boom_pivot": _X[14:16], "lift_cylinder_base": _X[0:2], "tilt_cylinder_base": _X[4:6],
    "lift_cylinder_rod": _X[2:4], "rocker_pivot": _X[6:8],
    "bucket_hinge": [_X[16], 0.325], "tilt_cylinder_rod": _X[8:10],
    "rocker_link": _X[10:12], "bucket_link": _X[12:14],
}
DESIGN_5T_BASE = BucketDesign()

REF = "LiuGong product specifications"
CLASSES = {
    # name: rated kg, op. weight kg, capacity m3, inner width m, wheelbase m, tyre, plate t m, description
    "3t": (3000, 10600, 1.8, 2.45, 2.80, "17.5-25", 0.016, "3 t class (ZL30 / LW300 type)"),
    "5t": (5000, 18452, 3.0, 2.88, 3.25, "23.5R25", 0.020, "5 t class, LiuGong 856 / 856III (paper)"),
    "7t": (7000, 24500, 4.2, 3.20, 3.45, "26.5R25", 0.022, "7 t class (LW700 type)"),
    "9t": (9000, 31000, 5.4, 3.45, 3.75, "29.5R25", 0.025, "9 t class (LW900 type)"),
    "12t": (12000, 40000, 7.0, 3.75, 4.10, "35/65R33", 0.028, "12 t class (LW1200 type)"),
    "15t": (15000, 52000, 8.8, 4.00, 4.45, "40/65R39", 0.030, "15 t class (XC9150 type, distributed drive)"),
    "35t": (35000, 129000, 20.0, 5.40, 6.00, "45/65R45", 0.045,
            "35 t class, XCMG XC9350 type electric distributed drive (public specs not found: designed)"),
}
# Empty-machine CoG behind the front axle, as a fraction of the wheelbase: 0.55 (45 % of the
# empty weight on the front axle, the usual counterweighted loader). The 35 t machine is the
# paper's (section 6), whose design rule pins it: with the load-proportional torque split the
# front axle must carry ~50 % of the torque empty and 70-75 % with 35 t in the bucket, at the
# first-gear pick-up; on this class's geometry (payload centroid 3.82 m ahead of the front
# axle in the carry pose) that needs 0.45 (0.55: 41 % / 65 %).
CG_BEHIND_FRONT_AXLE = {"35t": 0.45}
PROVENANCE_35T = {
    "vehicle.operating_weight": "designed: 35 t x 18 452 kg / 5 000 kg (LiuGong 856III operating mass / "
                                "rated load, LiuGong product specifications) = 129 t",
    "vehicle.cg": "designed: 0.45 wheelbase behind the front axle, from the paper's torque-split rule "
                  "(50 % front empty, 70-75 % full load, section 6)",
}
SOURCES_5T = {
    "vehicle.rated_load": f"source: LiuGong 856 rated load 5000 kg ({REF})",
    "vehicle.operating_weight": f"source: LiuGong 856III operating weight 18 452 kg ({REF})",
    "vehicle.spec_capacity": f"source: LiuGong 856 bucket 3.0 m3 ({REF})",
    "vehicle.wheelbase": f"source: LiuGong 856III wheelbase 3.25 m ({REF})",
    "vehicle.tyre_size": f"source: LiuGong 856III tyres 23.5R25 ({REF})",
    "vehicle.breakout_rating": f"source: LiuGong 856 / 856III breakout force 160 kN ({REF})",
    "vehicle.dump_clearance_rating": f"source: LiuGong 856 dump height 3.10 m ({REF})",
    "bucket.inner_width": "source: paper, 5 t loader bucket width B = 2.88 m (the paper, section 3)",
    "bucket.floor_length": "source: paper, 5 t loader bucket depth L1 = 1.1407 m (the paper, section 3)",
}
TYRE_RADIUS_5T = 0.765  # 23.5R25 loaded rolling radius (designed: ~0.95 of the 1.61 m diameter / 2)


def leaf_paths(data: dict, prefix: str = "") -> list[str]:
    """Dotted paths of every value (hard points and tuples count as one value)."""
    out = []
    for k, v in data.items():
        path = f"{prefix}{k}"
        if isinstance(v, dict):
            out += leaf_paths(v, path + ".")
        else:
            out.append(path)
    return out


def build(name: str, provisional: bool = False) -> dict:
    rated, weight, cap, width, wb, tyre, t, desc = CLASSES[name]
    base = DESIGN_5T_BASE.model_copy(update={"plate_thickness": t, "inner_width": width})
    if name == "5t":
        base = base.model_copy(update={"floor_length": 1.1407})
    bucket = fit_to_capacity(base, cap, keep_floor_length=(name == "5t"))
    scale = bucket.back_wall_height / DESIGN_5T_BASE.back_wall_height
    g5 = np.array(FIVE_T["bucket_hinge"])
    shift = (bucket.hinge_above_floor + bucket.plate_thickness) - scale * g5[1]
    pts = {k: [round(float(scale * v[0]), 5), round(float(scale * v[1] + shift), 5)]
           for k, v in FIVE_T.items()}
    lift_c = dict(LIFT_5T)
    tilt_c = dict(TILT_5T)
    for c in (lift_c, tilt_c):
        if c["bore"] is None:
            continue
        c["bore"] = round(c["bore"] * scale ** 1.5, 3)
        c["rod"] = round(c["rod"] * scale ** 1.5, 3)
        c["mass"] = round(c["mass"] * scale ** 3, 1)
    # closed length from the reference pose (boom lowest = lift fully retracted)
    # rounded down so the reference pose is at a (tiny) non-negative stroke: boom lowest = retracted
    ref_length = math.dist(pts["lift_cylinder_base"], pts["lift_cylinder_rod"])
    lift_c["closed_length"] = math.floor(ref_length * 1e6) / 1e6
    if provisional:
        lift_c.update(stroke=1.0, bore=0.16, rod=0.09, mass=0.0)
        tilt_c.update(closed_length=0.05, stroke=4.9, bore=0.2, rod=0.1, mass=0.0)
    else:
        lift_c["stroke"] = round(LIFT_5T["stroke"] * scale, 4)
        tilt_c["closed_length"] = round(TILT_5T["closed_length"] * scale, 4)
        tilt_c["stroke"] = round(TILT_5T["stroke"] * scale, 4)
    r_tyre = round(TYRE_RADIUS_5T * scale, 3)
    data = {
        "name": name,
        "description": desc,
        "vehicle": {
            "rated_load": float(rated), "operating_weight": float(weight), "spec_capacity": cap,
            "wheelbase": wb, "tyre_size": tyre, "tyre_rolling_radius": r_tyre,
            "cg": [round(-CG_BEHIND_FRONT_AXLE.get(name, 0.55) * wb, 3), round(1.6 * r_tyre, 3)],
            "carry_hinge_height": round(0.9 * scale, 3),
            "breakout_rating": 160e3 if name == "5t" else None,
            "dump_clearance_rating": 3.10 if name == "5t" else None,
        },
        "bucket": {k: (round(v, 6) if isinstance(v, float) else v) for k, v in bucket.model_dump().items()},
        "linkage": {**pts, "lift_cylinder": lift_c, "tilt_cylinder": tilt_c,
                    "boom_mass": round(MASSES_5T["boom"] * scale ** 3, 1),
                    "rocker_mass": round(MASSES_5T["rocker"] * scale ** 3, 1),
                    "link_mass": round(MASSES_5T["link"] * scale ** 3, 1)},
    }
    if name != "5t":
        data["vehicle"].pop("breakout_rating")
        data["vehicle"].pop("dump_clearance_rating")
    prov = {}
    for p in leaf_paths({k: data[k] for k in ("vehicle", "bucket", "linkage")}):
        prov[p] = (SOURCES_5T.get(p, "designed") if name == "5t"
                   else PROVENANCE_35T.get(p, "designed") if name == "35t" else "designed")
    data["provenance"] = prov
    return data


LIFT_5T = {"bore": 0.160, "rod": 0.090, "stroke": None, "count": 2, "relief_pressure": 18.0e6, "mass": 220.0}
TILT_5T = {"bore": None, "rod": 0.110, "closed_length": None, "stroke": None, "count": 1,
           "relief_pressure": 18.0e6, "mass": 300.0}
MASSES_5T = {"boom": 1900.0, "rocker": 380.0, "link": 60.0}


def derive_5t() -> None:
    """Cylinder strokes and the tilt bore of the 5 t machine from its kinematic targets."""
    from wheelloader.bucket import CylinderSpec, LinkageDesign, ZBarLinkage

    data = build("5t", provisional=True)
    ld = data["linkage"]
    long_tilt = CylinderSpec(bore=0.2, rod=0.1, closed_length=0.05, stroke=4.9, count=1, relief_pressure=18e6)
    ld = {**ld, "tilt_cylinder": long_tilt.model_dump(),
          "lift_cylinder": {**ld["lift_cylinder"], "stroke": 3.0}}
    lk = ZBarLinkage(LinkageDesign.model_validate(ld))
    bucket = Bucket(BucketDesign.model_validate(data["bucket"]))
    tip = bucket.cutting_edge
    a = math.radians(-45.0)
    hinge_top = 3.10 - (math.sin(a) * tip[0] + math.cos(a) * tip[1])  # dump clearance 3.10 m at 45 deg
    s1max = lk.lift_stroke_for_hinge_height(hinge_top)
    s1c = lk.lift_stroke_for_hinge_height(data["vehicle"]["carry_hinge_height"])
    targets = ((s1max, -50.0), (0.0, 44.0), (s1c, 44.0))  # dump at full lift, rack-back at ground/carry
    l2 = [0.05 + lk.tilt_stroke_for_angle(s, math.radians(t)) for s, t in targets]
    # stored per unit of the 5 t profile scale (build() multiplies by the class scale)
    scale = bucket.design.back_wall_height / DESIGN_5T_BASE.back_wall_height
    LIFT_5T["stroke"] = s1max / scale
    TILT_5T["closed_length"] = (l2[0] - 0.005) / scale
    TILT_5T["stroke"] = (max(l2[1:]) + 0.005) / scale - TILT_5T["closed_length"]
    # tilt bore: the 10 mm step whose SAE J732 breakout is closest to the 160 kN rating
    best = None
    for bore in np.arange(0.16, 0.30, 0.01):
        TILT_5T["bore"] = round(float(bore), 3)
        m = Machine(MachineConfig.model_validate(build("5t")))
        err = abs(m.breakout()["breakout_force_tilt_N"] - 160e3)
        if best is None or err < best[0]:
            best = (err, TILT_5T["bore"])
    TILT_5T["bore"] = best[1]


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    derive_5t()
    print("5t cylinders", LIFT_5T, TILT_5T)
    for name in CLASSES:
        data = build(name)
        cfg = MachineConfig.model_validate(data)
        m = Machine(cfg)
        r = m.ratings()
        text = (f"# Loader class {name}: {data['description']}\n"
                "# Machine frame: origin on the ground below the front-axle centre, x forward, z up [m].\n"
                "# Hard points are in the reference pose (boom lowest, bucket floor level). SI units.\n"
                "# provenance: 'source: ...' = public figure (cited), "
                "'designed' = examples/bucket/design_catalog.py\n")
        path = OUT / f"loader_{name}.yaml"
        path.write_text(text + yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
        print(name, f"heaped {Bucket(cfg.bucket).capacity.heaped_m3:.3f}",
              {k: round(v, 3) for k, v in r.items()})


if __name__ == "__main__":
    main()
