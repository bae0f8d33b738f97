"""Catalogue of bad inputs: every command and config file, each refused in one clear line.

Each case runs the CLI in-process (typer's CliRunner) on one bad input and checks what a user
must see: exit code 2, exactly one line on stderr, starting ``error:``, naming the file or
option, showing the value and saying what is allowed (a phrase chosen per case from what the
input's rule is, not copied from the output), no traceback, and nothing written in the output
folder the command was given. Every case is refused before any DEM run, so the file takes
seconds. A final probe checks that a 400-byte alias bomb fails in well under a second.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from wheelloader.cli import app

ROOT = Path(__file__).resolve().parents[1]
ORE = ROOT / "examples" / "materials" / "ore.yaml"
LOADER = ROOT / "examples" / "bucket" / "my_loader.yaml"
STROKES = ROOT / "examples" / "bucket" / "strokes_5t.csv"
CURVE = ROOT / "examples" / "curves" / "5t_repeat1.csv"
FORCE_CSV = ROOT / "examples" / "drivetrain" / "shovel_force_distance.csv"

BOMB = (
    "\n".join(
        ['a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
        + [f"{c}: &{c} [{','.join([f'*{p}'] * 9)}]" for p, c in zip("abcdefgh", "bcdefghi", strict=True)]
    )
    + "\n"
)

FILES = {
    "curve": CURVE,
    "ore": ORE,
    "loader": LOADER,
    "strokes": STROKES,
    "force": FORCE_CSV,
    "meas": ROOT / "examples" / "empirical" / "measurements.csv",
}
STROKES_HEAD = "time_s,lift_stroke_m,tilt_stroke_m,"
MEAS_HEAD = "loader,shovel_force_kN,bucket_width_m,bucket_depth_m,insertion_depth_m\n"


def _material(**replace: str) -> str:
    text = ORE.read_text(encoding="utf-8")
    for old, new in replace.items():
        assert old in text, old
        text = text.replace(old, new, 1)
    return text


def _bucket_mesh(path: Path, scale: float = 1.0, open_floor: bool = False) -> Path:
    import trimesh

    from wheelloader.bucket import load_class

    src = load_class("5t").bucket.export_stl(path.with_suffix(".src.stl"))
    mesh = trimesh.load_mesh(src)
    if open_floor:
        c = mesh.triangles_center
        keep = ~((np.abs(c[:, 1]) < 0.6) & (c[:, 2] < np.percentile(c[:, 2], 30)))
        mesh = trimesh.Trimesh(mesh.vertices, mesh.faces[keep])
    mesh.apply_scale(scale)
    mesh.export(path)
    return path


@pytest.fixture(scope="module")
def d(tmp_path_factory) -> Path:
    """A folder of bad input files (names used by the cases below as {d}/NAME)."""
    d = tmp_path_factory.mktemp("bad")
    files = {
        # material YAML
        "bomb.yaml": BOMB,
        "dupkey.yaml": _material(**{"name: crushed-ore": "name: crushed-ore\nname: other"}),
        "tag.yaml": "name: !!python/object/apply:os.system ['echo hi']\n",
        "bool.yaml": _material(**{"density_kg_m3: 3200.0": "density_kg_m3: true"}),
        "quoted.yaml": _material(**{"density_kg_m3: 3200.0": "density_kg_m3: '3200'"}),
        "nan.yaml": _material(**{"density_kg_m3: 3200.0": "density_kg_m3: .nan"}),
        "huge.yaml": _material(**{"shear_modulus_pa: 1.0e7": "shear_modulus_pa: 1.0e300"}),
        "poisson.yaml": _material(**{"poisson_ratio: 0.25": "poisson_ratio: 0.7"}),
        "typo.yaml": _material(**{"poisson_ratio: 0.25": "poison_ratio: 0.25"}),
        "empty.yaml": "",
        "list.yaml": "- 1\n- 2\n",
        "syntax.yaml": "name: [unclosed\n",
        "recursive.yaml": "a: &a [*a]\n",
        "deep.yaml": "a: " + "[" * 300 + "]" * 300 + "\n",
        "binary.yaml": "\udcff",
        "count0.yaml": _material(**{"count: 600": "count: 0"}),
        # pile YAML
        "pile_dup.yaml": "height: 1.0\nheight: 2.0\n",
        "pile_bool.yaml": "height: yes\n",
        # machine YAML
        "loader_bool.yaml": LOADER.read_text().replace("rated_load: 5000.0", "rated_load: true"),
        "loader_dup.yaml": LOADER.read_text().replace(
            "  wheelbase: 3.25", "  wheelbase: 3.25\n  wheelbase: 3.3"
        ),
        # vehicle YAML
        "vehicle_tag.yaml": "mass: !!python/name:os.system\n",
        # measurement CSV
        "meas_conflict.csv": MEAS_HEAD + "5t,160,2.88,1.1407,1.156\n5t,200,2.88,1.1407,1.156\n",
        "meas_repeat.csv": MEAS_HEAD + "5t,160,2.88,1.1407,1.156\n5t,160,2.88,1.1407,1.156\n",
        "meas_dupcol.csv": (
            "loader,shovel_force_kN,shovel_force_kN,bucket_width_m,bucket_depth_m\n5t,1,1,2,1\n"
        ),
        "meas_text.csv": MEAS_HEAD + "5t,lots,2.88,1.1407,1.156\n",
        "meas_nan.csv": MEAS_HEAD + "5t,nan,2.88,1.1407,1.156\n",
        "meas_huge.csv": MEAS_HEAD + "5t,1e300,2.88,1.1407,1.156\n",
        "meas_width.csv": MEAS_HEAD + "5t,160,-2.88,1.1407,1.156\n",
        "meas_empty.csv": "",
        "meas_missing.csv": "loader,shovel_force_kN,bucket_width_m\n5t,160,2.88\n",
        "meas_ragged.csv": MEAS_HEAD + "5t,160,2.88\n",
        "meas_bom_missing.csv": "\ufeffloader,shovel_force_kN,bucket_width_m\n5t,160,2.88\n",
        "meas_semicolon.csv": "loader;shovel_force_kN;bucket_width_m;bucket_depth_m\n5t;160;2.88;1.14\n",
        "meas_headonly.csv": MEAS_HEAD,
        # strokes / wrenches / force CSV
        "strokes_both.csv": STROKES_HEAD + "travel_m,speed_mps\n0,0,0.2,0,1\n1,0,0.2,1,1\n",
        "strokes_back.csv": STROKES_HEAD + "speed_mps\n0,0,0.2,1\n1,0,0.2,1\n0.5,0,0.2,1\n",
        "strokes_neg.csv": STROKES_HEAD + "speed_mps\n0,-0.1,0.2,1\n1,0,0.2,1\n",
        "strokes_long.csv": STROKES_HEAD + "speed_mps\n0,9.0,0.2,1\n1,0,0.2,1\n",
        "wrench_missing.csv": STROKES_HEAD + "fx_N\n0,0,0.2,1\n1,0,0.2,1\n",
        "wrench_huge.csv": STROKES_HEAD + "fx_N,fz_N,my_Nm\n0,0,0.2,1e300,0,0\n1,0,0.2,1,1,1\n",
        "strokes_time_huge.csv": STROKES_HEAD + "speed_mps\n0,0,0.2,1\n1e300,0,0.2,1\n",
        "pile_nested_inf.yaml": "pile:\n  height: .inf\n",
        "force_neg.csv": "distance_m,force_N\n0,0\n0.5,-100\n",
        "force_huge.csv": "distance_m,force_N\n0,0\n0.5,1e300\n",
        "curve_back.csv": "time_s,travel_m,lift_stroke_m,tilt_stroke_m,lift_force_N,tilt_force_N\n"
        "0,0,0,0.2,1,1\n1,0.1,0,0.2,1,1\n0.5,0.2,0,0.2,1,1\n",
        "meas_latin1.csv": "",
        # STL
        "corrupt.stl": "\x00\x13garbage\x7f" * 30,
        "text.stl": "hello world\n",
        "empty.stl": "",
        # plain files where folders are expected
        "a_file": "x\n",
    }
    for name, text in files.items():
        path = d / name
        if name == "binary.yaml":
            path.write_bytes(b"\xff\xfe\x00garbage")
        elif name == "meas_latin1.csv":
            path.write_bytes((MEAS_HEAD + "B\xe9b\xe9,160,2.88,1.14,1.0\n").encode("latin-1"))
        else:
            path.write_text(text, encoding="utf-8")
    _bucket_mesh(d / "mm.stl", scale=1000.0)
    _bucket_mesh(d / "open.stl", open_floor=True)
    _bucket_mesh(d / "bucket.stl")
    (d / "a_dir").mkdir()
    os.mkfifo(d / "fifo.yaml")  # reading it would block forever
    (d / "dangling").symlink_to(d / "no-such-target")
    (d / "loop_a").symlink_to(d / "loop_b")
    (d / "loop_b").symlink_to(d / "loop_a")
    return d


# (case id, argv with {d} = the bad-input folder, {o} = a fresh output path, {ore} etc. = FILES,
# text naming the
# file or option, the value as shown, a phrase saying what is allowed)
CASES: list[tuple[str, str, str, str, str]] = [
    # ---- config files (through calibrate repose, the cheapest reader of a material) ----
    ("yaml-bomb", "calibrate repose {d}/bomb.yaml", "bomb.yaml", "aliases", "write the values out"),
    ("yaml-dup-key", "calibrate repose {d}/dupkey.yaml", "dupkey.yaml", "'name'", "each key may appear once"),
    (
        "yaml-python-tag",
        "calibrate repose {d}/tag.yaml",
        "tag.yaml",
        "!!python/object/apply:os.system",
        "only plain YAML",
    ),
    ("yaml-bool-number", "calibrate repose {d}/bool.yaml", "material.density_kg_m3", "True", "allowed (0"),
    (
        "yaml-quoted-number",
        "calibrate repose {d}/quoted.yaml",
        "material.density_kg_m3",
        "'3200'",
        "allowed (0",
    ),
    ("yaml-nan", "calibrate repose {d}/nan.yaml", "material.density_kg_m3", "nan", "finite"),
    ("yaml-1e300", "calibrate repose {d}/huge.yaml", "material.shear_modulus_pa", "1e+300", "allowed (0"),
    ("yaml-poisson-0.7", "calibrate repose {d}/poisson.yaml", "material.poisson_ratio", "0.7", "allowed"),
    ("yaml-unknown-key", "calibrate repose {d}/typo.yaml", "poison_ratio", "0.25", "Extra inputs"),
    ("yaml-empty", "calibrate repose {d}/empty.yaml", "empty.yaml", "empty", "empty"),
    ("yaml-not-mapping", "calibrate repose {d}/list.yaml", "list.yaml", "list", "mapping"),
    ("yaml-syntax", "calibrate repose {d}/syntax.yaml", "syntax.yaml", "line 2", "not valid YAML"),
    ("yaml-recursive", "calibrate repose {d}/recursive.yaml", "recursive.yaml", "line 1", "recursive alias"),
    ("yaml-deep", "calibrate repose {d}/deep.yaml", "deep.yaml", "200 levels", "nested"),
    ("yaml-binary", "calibrate repose {d}/binary.yaml", "binary.yaml", "byte 0", "not UTF-8 text"),
    ("yaml-missing", "calibrate repose {d}/nope.yaml", "nope.yaml", "not found", "not found"),
    ("yaml-directory", "calibrate repose {d}/a_dir", "a_dir", "IsADirectoryError", "cannot read"),
    ("yaml-count-0", "calibrate repose {d}/count0.yaml", "repose_test.count", "0", "allowed [50, 200000]"),
    (
        "pile-dup-key",
        "shovel pile --material {ore} --pile {d}/pile_dup.yaml --cache {o}",
        "pile_dup.yaml",
        "'height'",
        "each key may appear once",
    ),
    (
        "out-dangling-link",
        "bucket show --out {d}/dangling",
        "--out",
        "dangling",
        "broken or looping symbolic",
    ),
    (
        "out-below-dangling-link",
        "dem settle --count 10 --vtk {d}/dangling/vtk",
        "--vtk",
        "dangling/vtk",
        "broken or looping symbolic",
    ),
    (
        "out-looping-link",
        "bucket trajectory {strokes} --out {d}/loop_a",
        "--out",
        "loop_a",
        "looping symbolic",
    ),
    ("yaml-device", "calibrate repose /dev/zero", "/dev/zero", "a device", "give a YAML file"),
    ("yaml-fifo", "calibrate repose {d}/fifo.yaml", "fifo.yaml", "a pipe", "give a YAML file"),
    ("csv-device", "empirical fit /dev/zero", "/dev/zero", "a device", "give a CSV file"),
    (
        "pile-nested-inf",
        "shovel pile --material {ore} --pile {d}/pile_nested_inf.yaml --cache {o}",
        "pile_nested_inf.yaml",
        "'inf'",
        "expected a finite number",
    ),
    (
        "pile-bool",
        "shovel pile --material {ore} --pile {d}/pile_bool.yaml --cache {o}",
        "pile_bool.yaml",
        "True",
        "expected a number",
    ),
    ("machine-bool", "bucket show {d}/loader_bool.yaml", "vehicle.rated_load", "True", "expected a number"),
    ("machine-dup-key", "bucket show {d}/loader_dup.yaml", "loader_dup.yaml", "'wheelbase'", "each key may"),
    (
        "vehicle-tag",
        "power accelerate --vehicle {d}/vehicle_tag.yaml",
        "vehicle_tag.yaml",
        "!!python/name:os.system",
        "only plain YAML",
    ),
    ("vehicle-missing", "power accelerate --vehicle {d}/none.yaml", "none.yaml", "not found", "not found"),
    # ---- CSV tables ----
    (
        "csv-conflicting-rows",
        "empirical fit {d}/meas_conflict.csv",
        "meas_conflict.csv, row 2",
        "'5t'",
        "a conflict",
    ),
    (
        "csv-duplicate-rows",
        "empirical fit {d}/meas_repeat.csv",
        "meas_repeat.csv, row 2",
        "'5t'",
        "a duplicate",
    ),
    (
        "csv-duplicate-column",
        "empirical fit {d}/meas_dupcol.csv",
        "meas_dupcol.csv",
        "'shovel_force_kN'",
        "each column named once",
    ),
    ("csv-text-cell", "empirical fit {d}/meas_text.csv", "shovel_force_kN", "'lots'", "expected > 0"),
    ("csv-nan-cell", "empirical fit {d}/meas_nan.csv", "shovel_force_kN", "nan", "expected > 0"),
    ("csv-1e300-force", "empirical fit {d}/meas_huge.csv", "shovel_force_kN", "1e+300", "< 100000"),
    ("csv-negative-width", "empirical fit {d}/meas_width.csv", "bucket_width_m", "-2.88", "expected > 0"),
    ("csv-empty", "empirical fit {d}/meas_empty.csv", "meas_empty.csv", "empty", "header row"),
    (
        "csv-missing-column",
        "empirical fit {d}/meas_missing.csv",
        "bucket_depth_m",
        "columns present",
        "missing column",
    ),
    (
        "csv-bom-missing-column",
        "empirical fit {d}/meas_bom_missing.csv",
        "bucket_depth_m",
        "columns present: 'loader, shovel_force_kN",
        "missing column",
    ),  # the BOM is not part of 'loader'
    ("csv-ragged-row", "empirical fit {d}/meas_ragged.csv", "row 1", "3 fields", "the header has 5"),
    (
        "csv-semicolons",
        "empirical fit {d}/meas_semicolon.csv",
        "meas_semicolon.csv",
        "'loader;shovel_force_kN",
        "separated by ';', use commas",
    ),
    (
        "csv-header-only",
        "empirical fit {d}/meas_headonly.csv",
        "meas_headonly.csv",
        "0 data rows",
        "at least 1 needed",
    ),
    (
        "csv-latin1",
        "empirical fit {d}/meas_latin1.csv",
        "meas_latin1.csv",
        "b'\\xe9'",
        "save the table as UTF-8",
    ),
    ("csv-missing-file", "empirical fit {d}/none.csv", "none.csv", "not found", "not found"),
    (
        "strokes-travel-and-speed",
        "bucket trajectory {d}/strokes_both.csv --out {o}/m.csv",
        "strokes_both.csv",
        "both columns",
        "give travel_m or speed_mps, not both",
    ),
    (
        "strokes-time-backwards",
        "bucket trajectory {d}/strokes_back.csv --out {o}/m.csv",
        "time_s",
        "0.5",
        "strictly increasing",
    ),
    (
        "strokes-negative",
        "bucket trajectory {d}/strokes_neg.csv --out {o}/m.csv",
        "lift_stroke_m",
        "-0.1",
        ">= 0",
    ),
    (
        "strokes-beyond-cylinder",
        "bucket trajectory {d}/strokes_long.csv --out {o}/m.csv",
        "row 1",
        "9",
        "stroke",
    ),
    (
        "wrenches-missing-column",
        "bucket forces {d}/wrench_missing.csv --out {o}/f.csv",
        "fz_N",
        "columns present",
        "missing column",
    ),
    (
        "wrenches-1e300",
        "bucket forces {d}/wrench_huge.csv --out {o}/f.csv",
        "fx_N",
        "1e+300",
        "at most 1e+13 in magnitude",
    ),
    (
        "strokes-time-1e300",
        "bucket trajectory {d}/strokes_time_huge.csv --out {o}/m.csv",
        "time_s",
        "1e+300",
        "at most 1e+13 in magnitude",
    ),
    (
        "curves-given-twice",
        "calibrate mechanical {ore} --class 5t --measured {curve} --measured {curve} --out {o}",
        "--measured",
        "5t_repeat1.csv",
        "each repeat's file once",
    ),
    ("force-negative", "power shovel --force {d}/force_neg.csv", "force_N", "-100", ">= 0"),
    ("force-1e300", "power shovel --force {d}/force_huge.csv", "force_N", "1e+300", "< 1e+09"),
    (
        "curves-time-backwards",
        "calibrate mechanical {ore} --class 5t --measured {d}/curve_back.csv --out {o}",
        "time_s",
        "0.5",
        "strictly increasing",
    ),
    # ---- STL meshes ----
    ("stl-corrupt", "bucket capacity {d}/corrupt.stl", "corrupt.stl", "not an STL", "neither binary"),
    ("stl-text", "bucket capacity {d}/text.stl", "text.stl", "no triangles", "neither binary"),
    ("stl-empty", "bucket capacity {d}/empty.stl", "empty.stl", "not an STL", "neither binary"),
    ("stl-millimetres", "bucket capacity {d}/mm.stl", "mm.stl", "2920 m", "millimetres"),
    ("stl-open", "bucket capacity {d}/open.stl", "open.stl", "hit no surface", "closed below its opening"),
    (
        "stl-spacing-100",
        "bucket capacity {d}/bucket.stl --spacing 100",
        "spacing",
        "100.0",
        "at most 0.0857 m",
    ),
    ("stl-spacing-0", "bucket capacity {d}/bucket.stl --spacing 0", "spacing", "0.0", "> 0"),
    ("stl-density", "bucket capacity {d}/bucket.stl --density -5", "--density", "-5.0", "> 0"),
    ("stl-missing", "bucket capacity {d}/none.stl", "none.stl", "none.stl", "existing STL"),
    (
        "shovel-bucket-stl-corrupt",
        "shovel simulate --material {ore} --out {o} --bucket-stl {d}/corrupt.stl --full-width",
        "corrupt.stl",
        "not an STL",
        "neither binary",
    ),
    ("density-bomb", "calibrate density {d}/bomb.yaml", "bomb.yaml", "aliases", "write the values out"),
    (
        "density-bool",
        "calibrate density {d}/bool.yaml",
        "material.density_kg_m3",
        "True",
        "expected a number",
    ),
    # ---- click's own refusals, in the same one line ----
    ("usage-bad-int", "dem settle --count many", "--count", "'many'", "valid integer"),
    ("usage-unknown-option", "bucket show --colour red", "bucket show", "--colour", "No such option"),
    ("usage-unknown-command", "dem settel", " dem: ", "'settel'", "Did you mean 'settle'"),
    (
        "usage-missing-argument",
        "bucket trajectory --out {o}/m.csv",
        "bucket trajectory",
        "'strokes_csv'",
        "Missing argument",
    ),
    ("usage-catalog-extra", "bucket catalog --json extra", "bucket catalog", "(extra)", "unexpected extra"),
    # ---- output paths ----
    ("out-is-file-demo", "demo --quick --out {d}/a_file", "--out", "a_file", "a folder (this is a file)"),
    ("out-below-file", "bucket show --out {d}/a_file/sub", "--out", "a_file/sub", "is a file"),
    ("out-is-file-bucket", "bucket show --out {d}/a_file", "--out", "a_file", "a folder (this is a file)"),
    (
        "plot-is-dir-linkage",
        "bucket linkage --lift-stroke 0.1 --tilt-stroke 0.2 --plot {d}/a_dir",
        "--plot",
        "a_dir",
        "(this is a folder)",
    ),
    (
        "plot-not-png",
        "bucket linkage --lift-stroke 0.1 --tilt-stroke 0.2 --plot {o}.txt",
        "--plot",
        ".txt",
        "ending in .png",
    ),
    (
        "trajectory-out-is-dir",
        "bucket trajectory {strokes} --out {d}/a_dir",
        "--out",
        "a_dir",
        "(this is a folder)",
    ),
    (
        "forces-out-below-file",
        "bucket forces {strokes} --out {d}/a_file/f.csv",
        "--out",
        "a_file/f.csv",
        "is a file",
    ),
    (
        "calibrate-bulk-out-file",
        "calibrate bulk {ore} --repose-angle 38 --out {d}/a_file",
        "--out",
        "a_file",
        "a folder (this is a file)",
    ),
    ("calibrate-screen-out-file", "calibrate screen {ore} --out {d}/a_file", "--out", "a_file", "a folder"),
    (
        "calibrate-mech-cache-file",
        "calibrate mechanical {ore} --class 5t --shovel-force-kn 100 --out {o} --pile-cache {d}/a_file",
        "--pile-cache",
        "a_file",
        "a folder",
    ),
    ("repose-vtk-file", "calibrate repose {ore} --vtk {d}/a_file", "--vtk", "a_file", "a folder"),
    ("settle-vtk-file", "dem settle --count 10 --vtk {d}/a_file", "--vtk", "a_file", "a folder"),
    ("empirical-plot-dir", "empirical fit {meas} --plot {d}/a_dir", "--plot", "a_dir", "(this is a folder)"),
    ("power-plot-file", "power cycle --plot {d}/a_file", "--plot", "a_file", "a folder"),
    (
        "shovel-simulate-out-file",
        "shovel simulate --material {ore} --out {d}/a_file",
        "--out",
        "a_file",
        "a folder",
    ),
    (
        "shovel-table-out-file",
        "shovel table --material {ore} --out {d}/a_file",
        "--out",
        "a_file",
        "a folder",
    ),
    (
        "shovel-cosim-out-file",
        "shovel cosim --material {ore} --out {d}/a_file",
        "--out",
        "a_file",
        "a folder",
    ),
    ("shovel-cache-file", "shovel pile --material {ore} --cache {d}/a_file", "--cache", "a_file", "a folder"),
    # ---- dem ----
    ("dem-info-radius-0", "dem info --radius 0", "radius", "0.0", "> 0"),
    ("dem-info-poisson", "dem info --poisson 0.7", "poisson", "0.7", "0.5"),
    ("dem-info-nan", "dem info --impact-speed nan", "--impact-speed", "nan", "a finite number"),
    ("dem-settle-count-0", "dem settle --count 0 --vtk {o}", "--count", "0", "at least 1"),
    (
        "dem-settle-count-1e9",
        "dem settle --count 1000000000 --vtk {o}",
        "--count",
        "1000000000",
        "GiB of memory",
    ),
    (
        "dem-settle-threads-99",
        "dem settle --count 10 --threads 99 --vtk {o}",
        "--threads",
        "99",
        "this machine's cores",
    ),
    ("dem-settle-radius-nan", "dem settle --radius nan", "--radius", "nan", "a finite number"),
    ("dem-settle-time-inf", "dem settle --time inf", "--time", "inf", "a finite number"),
    (
        "dem-settle-sphere-too-big",
        "dem settle --count 10 --radius 0.2 --width 0.1 --vtk {o}",
        "radius",
        "0.2",
        "smaller than its box",
    ),
    (
        "dem-settle-rolling-model",
        "dem settle --count 10 --rolling-model bogus --vtk {o}",
        "rolling_model",
        "'bogus'",
        "cdt",
    ),
    ("dem-settle-huge-density", "dem settle --density 1e300", "--density", "1e+300", "at most 1e+13"),
    (
        "dem-settle-seed-negative",
        "dem settle --count 10 --seed -1 --vtk {o}",
        "--seed",
        "-1",
        "an integer >= 0",
    ),
    # ---- bucket ----
    ("bucket-class-empty", "bucket show --class ''", "class", "''", "one of 3t"),
    ("bucket-class-unknown", "bucket show --class 4t", "class", "'4t'", "one of 3t"),
    (
        "bucket-class-and-config",
        "bucket show --class 5t --config {loader}",
        "--class/--config",
        "5t",
        "give only one",
    ),
    ("bucket-linkage-negative", "bucket linkage --lift-stroke -1 --tilt-stroke 0", "lift", "-1", "stroke"),
    (
        "bucket-linkage-half",
        "bucket linkage --lift-stroke 0.1",
        "options",
        "--lift-stroke",
        "give both strokes",
    ),
    (
        "bucket-linkage-nan",
        "bucket linkage --hinge-height nan --bucket-angle 0",
        "--hinge-height",
        "nan",
        "a finite number",
    ),
    (
        "bucket-start-x-nan",
        "bucket trajectory {strokes} --out {o}/m.csv --start-x nan",
        "--start-x",
        "nan",
        "a finite number",
    ),
    # ---- calibrate ----
    ("bulk-angle-95", "calibrate bulk {ore} --repose-angle 95 --out {o}", "repose_angle_deg", "95", "90"),
    (
        "bulk-method",
        "calibrate bulk {ore} --repose-angle 38 --method magic --out {o}",
        "--method",
        "'magic'",
        "one of",
    ),
    (
        "bulk-count-10",
        "calibrate bulk {ore} --repose-angle 38 --count 10 --out {o}",
        "--count",
        "10",
        "50 to 200000",
    ),
    (
        "bulk-density-1e300",
        "calibrate bulk {ore} --repose-angle 38 --bulk-density 1e300 --out {o}",
        "--bulk-density",
        "1e+300",
        "at most 1e+13",
    ),
    (
        "bulk-tolerance-0",
        "calibrate bulk {ore} --repose-angle 38 --tolerance 0 --out {o}",
        "repose_angle_deg",
        "0",
        "> 0",
    ),
    (
        "bulk-workers-0",
        "calibrate bulk {ore} --repose-angle 38 --workers 0 --out {o}",
        "--workers",
        "0",
        "at least 1 worker",
    ),
    ("repose-seed-negative", "calibrate repose {ore} --seed -1", "--seed", "-1", "an integer >= 0"),
    (
        "mech-force-negative",
        "calibrate mechanical {ore} --class 5t --shovel-force-kn -100 --out {o}",
        "--shovel-force-kn",
        "-100.0",
        "(0, 100000) kN",
    ),
    ("repose-count-0", "calibrate repose {ore} --count 0", "count", "0", "allowed [50, 200000]"),
    (
        "repose-count-1e8",
        "calibrate repose {ore} --count 100000000",
        "count",
        "100000000",
        "allowed [50, 200000]",
    ),
    ("repose-method", "calibrate repose {ore} --method sideways", "method", "'sideways'", "lifted_cylinder"),
    ("screen-count-10", "calibrate screen {ore} --count 10 --out {o}", "--count", "10", "50 to 200000"),
    (
        "bulk-scheduler-http",
        "calibrate bulk {ore} --repose-angle 38 --scheduler http://x:1 --out {o}",
        "--scheduler",
        "'http://x:1'",
        "tcp://host:port",
    ),
    (
        "mech-class",
        "calibrate mechanical {ore} --class 4t --shovel-force-kn 100 --out {o}",
        "class",
        "'4t'",
        "one of 3t",
    ),
    (
        "mech-method",
        "calibrate mechanical {ore} --class 5t --shovel-force-kn 100 --method x --out {o}",
        "--method",
        "'x'",
        "one of",
    ),
    (
        "mech-threads-99",
        "calibrate mechanical {ore} --class 5t --shovel-force-kn 100 --threads 99 --out {o}",
        "--threads",
        "99",
        "this machine's cores",
    ),
    (
        "mech-scale-0",
        "calibrate mechanical {ore} --class 5t --shovel-force-kn 100 --scale 0 --out {o}",
        "--scale",
        "0",
        "1 to 20",
    ),
    (
        "mech-force-nan",
        "calibrate mechanical {ore} --class 5t --shovel-force-kn nan --out {o}",
        "--shovel-force-kn",
        "nan",
        "a finite number",
    ),
    # ---- empirical ----
    ("fit-k-decimals", "empirical fit {meas} --k-decimals -3", "--k-decimals", "-3", "0 to 12"),
    (
        "fit-weighting",
        "empirical fit {meas} --weighting median",
        "weighting",
        "'median'",
        "'relative' or 'absolute'",
    ),
    ("fit-k-0", "empirical fit {meas} --k 0", "k", "0", "[0.001, 10]"),
    ("fit-k-tiny", "empirical fit {meas} --k 1e-300", "k", "1e-300", "[0.001, 10]"),  # L^1.25 underflows
    (
        "predict-K-1e300",
        "empirical predict --K 1e300 --k 1 --bucket-width 2 --bucket-depth 1",
        "--K",
        "1e+300",
        "at most 1e+13",
    ),
    (
        "predict-K-1e5",
        "empirical predict --K 1e5 --k 1 --bucket-width 2 --bucket-depth 1",
        "K",
        "100000.0",
        "(0, 1000]",
    ),
    (
        "predict-width-neg",
        "empirical predict --K 4 --k 1 --bucket-width -2 --bucket-depth 1",
        "bucket_width",
        "-2.0",
        "(0, 20]",
    ),
    (
        "predict-K-nan",
        "empirical predict --K nan --k 1 --bucket-width 2 --bucket-depth 1",
        "--K",
        "nan",
        "a finite number",
    ),
    # ---- power ----
    ("power-load", "power accelerate --load half", "--load", "'half'", "'none' or 'full'"),
    ("power-strategy", "power cycle --strategy turbo", "--strategy", "'turbo'", "one of"),
    ("power-peak-negative", "power shovel --peak-force-kN -5", "--peak-force-kN", "-5.0", "> 0"),
    ("power-peak-1e300", "power match --peak-force-kN 1e300", "--peak-force-kN", "1e+300", "at most 1e+13"),
    ("power-ground", "power shovel --ground moon", "ground", "'moon'", "gravel"),
    ("power-vehicle-name", "power cycle --vehicle 99t", "vehicle", "'99t'", ".yaml"),
    (
        "power-match-both",
        "power match --shovel-result {d}/a_dir --force {force}",
        "--shovel-result",
        "several",
        "--shovel-result alone",
    ),
    # ---- shovel ----
    ("shovel-class", "shovel pile --material {ore} --class 4t --cache {o}", "class", "'4t'", "one of 3t"),
    ("shovel-scale-0", "shovel pile --material {ore} --scale 0 --cache {o}", "scale", "0", "allowed"),
    (
        "shovel-threads-99",
        "shovel pile --material {ore} --threads 99 --cache {o}",
        "--threads",
        "99",
        "this machine's cores",
    ),
    (
        "shovel-material-bomb",
        "shovel pile --material {d}/bomb.yaml --cache {o}",
        "bomb.yaml",
        "aliases",
        "write the values out",
    ),
    (
        "shovel-engine",
        "shovel simulate --material {ore} --out {o} --engine abaqus --cache {o}c",
        "--engine",
        "'abaqus'",
        "wheelloader or liggghts",
    ),
    (
        "shovel-ranks-0",
        "shovel simulate --material {ore} --out {o} --ranks 0 --cache {o}c",
        "--ranks",
        "0",
        "at least 1",
    ),
    (
        "shovel-trajectory-both",
        "shovel simulate --material {ore} --out {o} --trajectory {d}/strokes_both.csv --cache {o}c",
        "strokes_both.csv",
        "both columns",
        "not both",
    ),
    (
        "shovel-speed-nan",
        "shovel simulate --material {ore} --out {o} --speed nan --cache {o}c",
        "--speed",
        "nan",
        "a finite number",
    ),
    (
        "shovel-slice-and-full",
        "shovel simulate --material {ore} --out {o} --slice-width 0.3 --full-width --cache {o}c",
        "--slice-width/--full-width",
        "0.3",
        "give only one",
    ),
    (
        "shovel-table-classes",
        "shovel table --material {ore} --classes 5t,4t --out {o} --cache {o}c",
        "--classes",
        "'4t'",
        "classes of the catalog",
    ),
    (
        "shovel-table-workers",
        "shovel table --material {ore} --workers 0 --out {o} --cache {o}c",
        "--workers",
        "0",
        "at least 1",
    ),
    ("cosim-class", "shovel cosim --material {ore} --class 5t --out {o} --cache {o}c", "5t", "5t", "35t"),
    (
        "cosim-strategy",
        "shovel cosim --material {ore} --strategy best --out {o} --cache {o}c",
        "--strategy",
        "'best'",
        "one of",
    ),
    (
        "cosim-interval",
        "shovel cosim --material {ore} --interval 1 --out {o} --cache {o}c",
        "interval",
        "1.0",
        "0.05",
    ),
]


@pytest.fixture
def no_dem(monkeypatch):
    """A case that is not refused must not start a DEM run or a sweep: fail at once instead."""
    from wheelloader.calibration import sweeps
    from wheelloader.dem.simulation import Simulation

    def refuse(*args, **kwargs):
        raise RuntimeError("a DEM run or sweep started: the bad input was accepted")

    monkeypatch.setattr(Simulation, "_run_window", refuse)
    monkeypatch.setattr(sweeps, "run_sweep", refuse)


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_bad_input_is_one_clear_line(case, d: Path, tmp_path: Path, no_dem) -> None:
    import shlex

    _, argv, names, value, allowed = case
    out = tmp_path / "out"
    args = [a.format(d=d, o=out, **FILES) for a in shlex.split(argv)]
    before = sorted(p.name for p in d.iterdir())
    result = CliRunner().invoke(app, args)
    stderr = result.stderr
    assert result.exit_code == 2, (result.exit_code, stderr, result.stdout, result.exception)
    assert "Traceback" not in stderr + result.stdout
    lines = [ln for ln in stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, stderr
    line = lines[0]
    assert line.startswith("error: "), line
    for expected in (names, value, allowed):
        assert expected in line, (expected, line)
    assert len(line) < 600, line  # never the raw (expanded) input
    # nothing half-written: the output path was not created, the input folder unchanged
    assert not out.exists() and not Path(f"{out}c").exists() and not Path(f"{out}.txt").exists()
    assert sorted(p.name for p in d.iterdir()) == before


def test_catalogue_covers_every_command() -> None:
    import typer.main

    root = typer.main.get_command(app)
    commands = {"demo"} | {
        f"{g} {c}" for g, grp in root.commands.items() if hasattr(grp, "commands") for c in grp.commands
    }
    covered = {" ".join(c[1].split()[:2]) for c in CASES} | {c[1].split()[0] for c in CASES}
    missing = {c for c in commands if c not in covered}
    assert missing == set() and len(CASES) >= 80, (missing, len(CASES))


def test_alias_bomb_fails_fast(tmp_path: Path) -> None:
    from wheelloader.config import read_yaml
    from wheelloader.errors import InputError

    path = tmp_path / "bomb.yaml"
    path.write_text(BOMB)
    assert len(BOMB.encode()) < 450  # the 400-byte file of the report: 9^9 strings once expanded
    start = time.perf_counter()
    with pytest.raises(InputError, match="expands to more than 100000 values"):
        read_yaml(path)
    assert time.perf_counter() - start < 0.5


def test_scheduler_address_warns_that_it_runs_code(tmp_path: Path) -> None:
    # refused afterwards (bad count), so nothing connects; the warning comes first, on stderr
    result = CliRunner().invoke(
        app,
        [
            "calibrate",
            "screen",
            str(ORE),
            "--scheduler",
            "tcp://10.0.0.1:8786",
            "--count",
            "10",
            "--out",
            str(tmp_path / "o"),
        ],
    )
    assert result.exit_code == 2
    assert "runs the code it is sent" in result.stderr and "tcp://10.0.0.1:8786" in result.stderr


def test_help_keeps_units_in_square_brackets() -> None:
    result = CliRunner().invoke(app, ["dem", "settle", "--help"])
    assert result.exit_code == 0
    assert "Sphere radius [m]" in result.stdout and "Density [kg/m^3]" in result.stdout


def test_memory_estimate_refuses_what_cannot_fit_and_passes_real_runs() -> None:
    from wheelloader.errors import InputError
    from wheelloader.resources import (
        BASELINE_BYTES,
        BYTES_PER_SPHERE,
        check_particle_memory,
        physical_memory,
    )

    total = physical_memory()
    assert total is not None and total > 1024**3  # os.sysconf reads it on Linux
    fits = (total - BASELINE_BYTES) // BYTES_PER_SPHERE
    assert check_particle_memory(fits) == fits  # the largest count that fits passes
    assert check_particle_memory(200_000) == 200_000  # the largest repose test of a material file
    with pytest.raises(InputError, match="GiB of memory"):
        check_particle_memory(fits + 1)
    with pytest.raises(InputError, match="GiB of memory"):  # clumps count every sphere
        check_particle_memory(fits // 3 + 1, spheres_per_particle=3)
