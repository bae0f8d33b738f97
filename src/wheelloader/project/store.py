"""Stage results stored under a hash of their inputs, each with a checksum.

``OUT/stages/<stage>/<key>.json`` holds ``{"format", "stage", "key", "inputs", "result",
"sha256"}``: ``sha256`` is the SHA-256 of the canonical JSON of ``result``. A file that does
not parse, lacks a field, carries another key or whose checksum does not match (a truncated
or edited file) is reported as corrupt and never trusted: the stage is computed again.
Files are written whole (temporary name, then renamed), so an interrupted write leaves the
old file or none.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ..results import to_jsonable

__all__ = ["FORMAT", "StageStore", "canonical_json", "digest", "stable_digest", "stage_key"]

FORMAT = "wheelloader-stage-1"
#: result keys left out of :func:`stable_digest`: wall times change from run to run, paths with
#: the output folder; neither changes what a later stage computes
VOLATILE_KEYS = frozenset(
    {"wall_s", "runtime_s", "wall_time_s", "dem_wall_time_s", "pile_build_s", "files", "timing", "source"}
)


def _clean(obj: Any) -> Any:
    """JSON-ready form (:func:`~wheelloader.results.to_jsonable`: NaN and inf become null, JSON has
    neither)."""
    obj = to_jsonable(obj)
    if isinstance(obj, float) and not math.isfinite(obj):
        return repr(obj)
    if isinstance(obj, Mapping):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    return obj


def canonical_json(obj: Any) -> str:
    """``obj`` as canonical JSON (sorted keys, no spaces, NaN/inf as null)."""
    return json.dumps(_clean(obj), sort_keys=True, separators=(",", ":"), allow_nan=False)


def digest(obj: Any) -> str:
    """SHA-256 (hex) of :func:`canonical_json` of ``obj``."""
    return hashlib.sha256(canonical_json(obj).encode("utf-8")).hexdigest()


def _strip(obj: Any) -> Any:
    if isinstance(obj, Mapping):
        return {k: _strip(v) for k, v in obj.items() if k not in VOLATILE_KEYS}
    if isinstance(obj, (list, tuple)):
        return [_strip(v) for v in obj]
    return obj


def stable_digest(result: Any) -> str:
    """Digest of a stage result without its volatile entries (:data:`VOLATILE_KEYS`): what a
    downstream stage's key covers of it."""
    return digest(_strip(_clean(result)))


def stage_key(stage: str, inputs: Mapping[str, Any], upstream: Mapping[str, str], code: str) -> str:
    """Key (hex, 32 characters) of a stage: its name, its inputs, the stable digests of the
    upstream results it reads and the code stamp."""
    return digest({"stage": stage, "inputs": inputs, "upstream": dict(upstream), "code": code})[:32]


class StageStore:
    """The folder of stored stage results (module doc)."""

    def __init__(self, directory: str | Path) -> None:
        self.directory = Path(directory)

    def path(self, stage: str, key: str) -> Path:
        """Where stage ``stage`` with key ``key`` is stored."""
        return self.directory / stage / f"{key}.json"

    def load(self, stage: str, key: str) -> tuple[dict | None, str]:
        """(result, status): status ``"missing"``, ``"ok"`` or ``"corrupt: <why>"`` (result None
        unless ``"ok"``)."""
        path = self.path(stage, key)
        if not path.exists():
            return None, "missing"
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
            if data.get("format") != FORMAT or data.get("key") != key or data.get("stage") != stage:
                return None, "corrupt: wrong format, stage or key"
            if digest(data["result"]) != data["sha256"]:
                return None, "corrupt: checksum mismatch"
            return data["result"], "ok"
        except (OSError, ValueError, KeyError, TypeError, AttributeError) as exc:
            return None, f"corrupt: {type(exc).__name__}"

    def save(self, stage: str, key: str, inputs: Mapping[str, Any], result: Mapping[str, Any]) -> Path:
        """Store ``result`` (JSON-ready after :func:`~wheelloader.results.to_jsonable`)."""
        path = self.path(stage, key)
        path.parent.mkdir(parents=True, exist_ok=True)
        clean = _clean(result)
        data = {
            "format": FORMAT,
            "stage": stage,
            "key": key,
            "inputs": _clean(inputs),
            "result": clean,
            "sha256": digest(clean),
        }
        tmp = path.with_suffix(".json.part")
        tmp.write_text(json.dumps(data, sort_keys=True, allow_nan=False), encoding="utf-8")
        os.replace(tmp, path)
        return path
