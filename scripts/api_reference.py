"""Generate the API reference pages ``docs/api/<subpackage>.md`` from the code itself.

One page per sub-package (its public names, ``__all__``) and one for the shared top-level
modules (``wheelloader.md``): for every name its kind, signature (``inspect.signature``) and
docstring; for classes their public members, pydantic fields (with the unit and range the
field description states) or dataclass fields. Module-level constants take the docstring
written under their assignment (read with ``ast``). No dependency beyond the standard library.

Usage: ``PYTHONPATH=src python scripts/api_reference.py [OUT_DIR]`` (default ``docs/api``);
``tests/test_api_reference.py`` checks the committed pages are current.
"""

from __future__ import annotations

import ast
import dataclasses
import importlib
import inspect
import re
import sys
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import Any

SUBPACKAGES = ("bucket", "calibration", "dem", "drivetrain", "empirical", "project", "report", "shovel")
"""The sub-packages of ``wheelloader`` that get a page each."""
CORE_MODULES = ("config", "constants", "errors", "outputs", "resources", "results", "tables", "validation")
"""The shared top-level modules, documented together on ``wheelloader.md``."""
DEFAULT_OUT = Path(__file__).resolve().parents[1] / "docs" / "api"

_ADDRESS = re.compile(r" at 0x[0-9a-fA-F]+")
_QUOTED_ANNOTATION = re.compile(r"(: |-> )'([^']*)'")


def _clean(text: str) -> str:
    """Drop memory addresses from reprs so that pages do not change from run to run."""
    return _ADDRESS.sub("", text)


def _signature(obj: Callable[..., Any], name: str) -> str:
    """``name(params) -> return``; postponed annotations shown without their quotes."""
    try:
        sig = str(inspect.signature(obj))
    except (TypeError, ValueError):
        return f"{name}(...)"
    return _clean(f"{name}{_QUOTED_ANNOTATION.sub(lambda m: m.group(1) + m.group(2), sig)}")


def _attribute_docs(module: ModuleType) -> dict[str, str]:
    """Docstrings written under module-level assignments (``NAME = value`` then a string)."""
    try:
        tree = ast.parse(inspect.getsource(module))
    except (OSError, TypeError):
        return {}
    docs: dict[str, str] = {}
    body = tree.body
    for node, nxt in zip(body, body[1:], strict=False):
        targets = node.targets if isinstance(node, ast.Assign) else (
            [node.target] if isinstance(node, ast.AnnAssign) else [])
        if (isinstance(nxt, ast.Expr) and isinstance(nxt.value, ast.Constant)
                and isinstance(nxt.value.value, str)):
            for target in targets:
                if isinstance(target, ast.Name):
                    docs[target.id] = inspect.cleandoc(nxt.value.value)
    return docs


def _package_modules(package: ModuleType) -> list[ModuleType]:
    """The package and the submodules its import loaded (they define what it re-exports)."""
    prefix = package.__name__ + "."
    subs = sorted((m for n, m in list(sys.modules.items()) if n.startswith(prefix) and m is not None),
                  key=lambda m: m.__name__)
    return [package, *subs]


def constant_doc(name: str, modules: list[ModuleType]) -> str:
    """The attribute docstring of constant ``name``: searched in ``modules``, then in every
    module that defines it under that name (a re-export from ``wheelloader.constants``)."""
    for module in modules:
        doc = _attribute_docs(module).get(name)
        if doc:
            return doc
    for module in [importlib.import_module(f"wheelloader.{m}") for m in CORE_MODULES]:
        doc = _attribute_docs(module).get(name)
        if doc:
            return doc
    return ""


def own_docstring(obj: Any) -> str:
    """The docstring ``obj`` was written with; "" for none (a dataclass's generated signature
    and a docstring inherited from a base class do not count)."""
    if inspect.isclass(obj):
        doc = obj.__dict__.get("__doc__") or ""
        if dataclasses.is_dataclass(obj) and doc.startswith(f"{obj.__name__}("):
            return ""
        return inspect.cleandoc(doc) if doc else ""
    doc = getattr(obj, "__doc__", None)
    if isinstance(obj, property | staticmethod | classmethod):
        doc = getattr(getattr(obj, "fget", None) or getattr(obj, "__func__", None), "__doc__", None)
    return inspect.cleandoc(doc) if isinstance(doc, str) and doc else ""


def _kind(obj: Any) -> str:
    if inspect.isclass(obj):
        return "class"
    if inspect.ismodule(obj):
        return "module"
    if callable(obj):
        return "function"
    return "constant"


def _members(cls: type) -> list[tuple[str, Any]]:
    """Public methods and properties the class itself defines (not its bases')."""
    out = []
    for name, member in cls.__dict__.items():
        if name.startswith("_") or name in ("model_config", "model_fields", "model_computed_fields"):
            continue
        if isinstance(member, property | staticmethod | classmethod) or inspect.isfunction(member) or (
                type(member).__name__ == "cached_property"):
            out.append((name, member))
    return out


def _fields_table(cls: type) -> list[str]:
    """Markdown rows of pydantic model fields or dataclass fields."""
    fields = getattr(cls, "model_fields", None)
    if isinstance(fields, dict) and fields:
        rows = ["| field | type | default | description |", "|---|---|---|---|"]
        for fname, info in fields.items():
            default = "required" if info.is_required() else _clean(repr(info.default))
            ann = getattr(info.annotation, "__name__", None) or _clean(str(info.annotation))
            rows.append(f"| `{fname}` | `{ann}` | `{default}` | {info.description or ''} |")
        return rows
    if dataclasses.is_dataclass(cls):
        rows = ["| field | type |", "|---|---|"]
        for f in dataclasses.fields(cls):
            if not f.name.startswith("_"):
                ftype = f.type if isinstance(f.type, str) else getattr(f.type, "__name__", str(f.type))
                rows.append(f"| `{f.name}` | `{ftype}` |")
        return rows
    return []


def _member_text(cls: type, name: str, member: Any) -> list[str]:
    if isinstance(member, property) or type(member).__name__ == "cached_property":
        head = f"- `{name}` (property)"
        doc = own_docstring(member.fget if isinstance(member, property) else member.func)
    else:
        func = member.__func__ if isinstance(member, staticmethod | classmethod) else member
        head = f"- `{_signature(func, name)}`"
        doc = own_docstring(func)
    first = doc.split("\n\n")[0].replace("\n", " ") if doc else "(no docstring)"
    return [f"{head}: {first}"]


def public_names(module: ModuleType) -> list[str]:
    """The public names of ``module`` (its ``__all__``), sorted case-insensitively."""
    return sorted(set(getattr(module, "__all__", [])), key=lambda n: (n.lower(), n))


def describe(name: str, obj: Any, modules: list[ModuleType]) -> tuple[str, str]:
    """(kind, docstring) of a public name; the docstring is "" when none was written."""
    kind = _kind(obj)
    doc = constant_doc(name.rsplit(".", 1)[-1], modules) if kind == "constant" else own_docstring(obj)
    return kind, doc


def render_entry(name: str, obj: Any, modules: list[ModuleType]) -> list[str]:
    """The Markdown section of one public name."""
    kind, doc = describe(name, obj, modules)
    lines = [f"### `{name}`", ""]
    if kind == "class" and isinstance(getattr(obj, "model_fields", None), dict):
        # a pydantic model: its generated signature repeats the constraints (in a form that
        # depends on import order); the fields table states type, default, unit and range
        lines += [f"*class* `{name}(**fields)` (pydantic model)", ""]
    elif kind in ("class", "function"):
        lines += [f"*{kind}* `{_signature(obj, name)}`", ""]
    elif kind == "constant":
        lines += [f"*constant* `{name} = {_clean(repr(obj))[:200]}`", ""]
    else:
        lines += [f"*{kind}* `{obj.__name__}`", ""]
    lines += [doc or "(no docstring)", ""]
    if kind == "class":
        table = _fields_table(obj)
        if table:
            lines += ["Fields:", "", *table, ""]
        members = _members(obj)
        if members:
            lines += ["Members:", ""]
            for mname, member in members:
                lines += _member_text(obj, mname, member)
            lines.append("")
    return lines


def render_module_page(title: str, modules: list[ModuleType], entries: list[tuple[str, Any]]) -> str:
    """A page: title, the first module's docstring, a contents list and one section per name."""
    intro = inspect.getdoc(modules[0]) or ""
    lines = [f"# `{title}`", "", "<!-- generated by scripts/api_reference.py; do not edit by hand -->", "",
             intro, "", "## Contents", ""]
    lines += [f"- [`{name}`](#{name.lower()})" for name, _ in entries]
    lines += ["", "## Reference", ""]
    for name, obj in entries:
        lines += render_entry(name, obj, modules)
    return "\n".join(lines).rstrip() + "\n"


def subpackage_entries(sub: str) -> tuple[list[ModuleType], list[tuple[str, Any]]]:
    """The modules of sub-package ``sub`` and its public (name, object) pairs."""
    package = importlib.import_module(f"wheelloader.{sub}")
    modules = _package_modules(package)
    return modules, [(name, getattr(package, name)) for name in public_names(package)]


def core_entries() -> tuple[list[ModuleType], list[tuple[str, Any]]]:
    """The shared top-level modules and their public names, prefixed by the module name."""
    modules = [importlib.import_module("wheelloader")] + [
        importlib.import_module(f"wheelloader.{m}") for m in CORE_MODULES]
    entries = []
    for module in modules[1:]:
        short = module.__name__.rsplit(".", 1)[1]
        entries += [(f"{short}.{name}", getattr(module, name)) for name in public_names(module)]
    return modules, entries


def all_entries() -> dict[str, tuple[list[ModuleType], list[tuple[str, Any]]]]:
    """Page file name -> (modules, public entries) for every page."""
    pages = {f"{sub}.md": subpackage_entries(sub) for sub in SUBPACKAGES}
    pages["wheelloader.md"] = core_entries()
    return pages


def render_all() -> dict[str, str]:
    """Page file name -> Markdown text, for every page."""
    pages = {}
    for fname, (modules, entries) in all_entries().items():
        title = "wheelloader" if fname == "wheelloader.md" else f"wheelloader.{fname[:-3]}"
        pages[fname] = render_module_page(title, modules, entries)
    pages["index.md"] = _index(pages)
    return pages


def _index(pages: dict[str, str]) -> str:
    lines = ["# API reference", "", "<!-- generated by scripts/api_reference.py; do not edit by hand -->", "",
             "One page per sub-package, generated from the public names (`__all__`) and their docstrings;",
             "regenerate with `PYTHONPATH=src python scripts/api_reference.py`. Units are SI unless a",
             "docstring says otherwise.", ""]
    lines += [f"- [`{'wheelloader' if f == 'wheelloader.md' else 'wheelloader.' + f[:-3]}`]({f})"
              for f in sorted(pages)]
    return "\n".join(lines) + "\n"


def main(argv: list[str]) -> int:
    """Write every page under ``argv[0]`` (default ``docs/api``); returns the exit code."""
    out = Path(argv[0]) if argv else DEFAULT_OUT
    out.mkdir(parents=True, exist_ok=True)
    for fname, text in render_all().items():
        (out / fname).write_text(text, encoding="utf-8")
        print(f"wrote {out / fname}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
