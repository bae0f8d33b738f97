"""The API reference pages under docs/api/ are current, and every public name is documented."""

from __future__ import annotations

import importlib.util
import inspect
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
API_DIR = ROOT / "docs" / "api"


def _load_generator():
    spec = importlib.util.spec_from_file_location("api_reference", ROOT / "scripts" / "api_reference.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


api = _load_generator()
PAGES = api.all_entries()

# Sub-packages whose callables taking or returning a float must name a unit in their docstring.
UNIT_CHECKED = {"bucket.md", "drivetrain.md", "empirical.md", "project.md", "report.md", "wheelloader.md"}
# A unit in brackets ([m], [-]), "SI", or a unit symbol of the quantities the toolkit handles.
UNIT = re.compile(r"\[[^\]]+\]|\bSI\b|dimensionless|\b(?:m|s|N|kg|Pa|W|J|rad|deg|kN|kW|N m|m/s|m\^3)\b")
# Public names of other owners' sub-packages still without a docstring on this branch; the
# page marks them "(no docstring)" until their module documents them.
KNOWN_UNDOCUMENTED = {"calibration.SCREENING_FACTORS"}


def test_committed_pages_are_current():
    """The committed pages equal what the generator writes now (rerun the script if not)."""
    expected = api.render_all()
    committed = {p.name: p.read_text(encoding="utf-8") for p in API_DIR.glob("*.md")}
    assert sorted(committed) == sorted(expected)
    stale = [name for name, text in expected.items() if committed[name] != text]
    assert not stale, f"stale API pages {stale}: run PYTHONPATH=src python scripts/api_reference.py"


def test_every_subpackage_has_a_page_listing_all_its_public_names():
    for sub in api.SUBPACKAGES:
        package = importlib.import_module(f"wheelloader.{sub}")
        text = (API_DIR / f"{sub}.md").read_text(encoding="utf-8")
        names = set(package.__all__)
        assert names, sub
        for name in names:
            assert f"### `{name}`" in text, (sub, name)


@pytest.mark.parametrize("page", sorted(PAGES))
def test_every_public_name_has_a_docstring(page):
    modules, entries = PAGES[page]
    prefix = "" if page == "wheelloader.md" else page[:-3] + "."
    missing = [prefix + name for name, obj in entries
               if not api.describe(name, obj, modules)[1] and prefix + name not in KNOWN_UNDOCUMENTED]
    assert not missing, f"public names without a docstring: {missing}"


def _takes_or_returns_float(obj) -> bool:
    try:
        sig = inspect.signature(obj)
    except (TypeError, ValueError):
        return False
    annotations = [str(p.annotation) for p in sig.parameters.values()] + [str(sig.return_annotation)]
    return any(re.search(r"\bfloat\b|ndarray", a) for a in annotations)


@pytest.mark.parametrize("page", sorted(UNIT_CHECKED))
def test_docstrings_of_quantities_name_their_units(page):
    modules, entries = PAGES[page]
    vague = [name for name, obj in entries
             if callable(obj) and _takes_or_returns_float(obj)
             and not UNIT.search(api.describe(name, obj, modules)[1])]
    assert not vague, f"docstrings taking or returning quantities without a unit: {vague}"


def test_the_generator_sees_constant_docstrings_and_hides_generated_ones():
    """A constant's docstring is the string under its assignment; a dataclass without a
    docstring of its own counts as undocumented (its generated signature is not one)."""
    from dataclasses import dataclass

    from wheelloader import constants

    assert api.constant_doc("GRAVITY", [constants]).startswith("Gravitational acceleration [m/s^2]")

    @dataclass
    class Bare:
        x: float

    assert api.own_docstring(Bare) == ""
