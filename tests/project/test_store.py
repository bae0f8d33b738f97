"""Stored stage results: keyed by their inputs, checksummed, a corrupt file never trusted."""

from __future__ import annotations

import hashlib
import json

from wheelloader.project.store import StageStore, canonical_json, stable_digest, stage_key


def test_checksum_is_sha256_of_the_canonical_result(tmp_path):
    store = StageStore(tmp_path)
    result = {"b": 1.5, "a": [1, 2, float("nan")], "wall_s": 3.0}
    path = store.save("s", "k1", {"x": 1}, result)
    data = json.loads(path.read_text())
    text = json.dumps({"a": [1, 2, None], "b": 1.5, "wall_s": 3.0}, sort_keys=True, separators=(",", ":"))
    assert data["sha256"] == hashlib.sha256(text.encode()).hexdigest()
    assert canonical_json(result) == text
    loaded, status = store.load("s", "k1")
    assert status == "ok" and loaded == {"a": [1, 2, None], "b": 1.5, "wall_s": 3.0}


def test_truncated_or_edited_result_is_corrupt(tmp_path):
    store = StageStore(tmp_path)
    path = store.save("s", "k1", {}, {"force_N": 160e3})
    text = path.read_text()
    path.write_text(text[: len(text) // 2])  # truncated: does not parse
    assert store.load("s", "k1") == (None, "corrupt: JSONDecodeError")
    path.write_text(text.replace("160000.0", "170000.0"))  # parses, but the checksum does not match
    assert store.load("s", "k1") == (None, "corrupt: checksum mismatch")
    assert store.load("s", "other") == (None, "missing")


def test_key_follows_inputs_and_upstream_not_wall_time():
    k = stage_key("table", {"scale": 8.0}, {"calibration": "abc"}, "code1")
    assert k == stage_key("table", {"scale": 8.0}, {"calibration": "abc"}, "code1")
    assert k != stage_key("table", {"scale": 9.0}, {"calibration": "abc"}, "code1")
    assert k != stage_key("table", {"scale": 8.0}, {"calibration": "abd"}, "code1")
    assert k != stage_key("table", {"scale": 8.0}, {"calibration": "abc"}, "code2")
    # an upstream result computed again with other wall times gives the same digest
    assert stable_digest({"x": 1.0, "wall_s": 3.0, "timing": {"wall_s": 4}}) == stable_digest(
        {"x": 1.0, "wall_s": 9}
    )
    assert stable_digest({"x": 1.0}) != stable_digest({"x": 1.0000001})
