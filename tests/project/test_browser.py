"""The report opened in a real browser (headless Chromium): every image decoded, every table
with its rows, no console error; plus a screenshot."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest

CHROMIUM = (
    shutil.which("chromium")
    or shutil.which("chromium-browser")
    or ("/usr/bin/chromium" if Path("/usr/bin/chromium").exists() else None)
)

# runs before the page's own content: console errors and uncaught errors are recorded, and once
# the page has loaded the images, tables and errors are written into the DOM for --dump-dom
PROBE = """<script>
window.__errors = [];
(function () {
  var original = console.error;
  console.error = function () { window.__errors.push(Array.prototype.join.call(arguments, ' '));
                                 original.apply(console, arguments); };
  window.addEventListener('error', function (e) { window.__errors.push(String(e.message || e.type)); }, true);
  window.addEventListener('load', function () {
    var images = Array.prototype.map.call(document.images, function (im) {
      return {id: im.closest('figure') ? im.closest('figure').id : '', complete: im.complete,
              width: im.naturalWidth, height: im.naturalHeight}; });
    var tables = Array.prototype.map.call(document.querySelectorAll('table'), function (t) {
      return {id: t.id, rows: t.tBodies.length ? t.tBodies[0].rows.length : 0,
              declared: parseInt(t.getAttribute('data-rows') || '-1', 10)}; });
    var out = document.createElement('pre');
    out.id = '__probe';
    out.textContent = JSON.stringify({images: images, tables: tables, errors: window.__errors});
    document.body.appendChild(out);
  });
})();
</script>"""


def _chromium(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [
            CHROMIUM,
            "--headless",
            "--disable-gpu",
            "--no-sandbox",
            "--hide-scrollbars",
            "--virtual-time-budget=5000",
            *args,
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )


@pytest.mark.skipif(
    CHROMIUM is None,
    reason="Chromium not installed (Debian package `chromium`; `make test` installs it when run as root)",
)
def test_report_in_headless_chromium(tiny_run, tmp_path):
    _, out, run = tiny_run
    html = (out / "report.html").read_text(encoding="utf-8")
    assert "http://" not in html.replace("http://www.w3.org", "") and "https://" not in html  # no network
    figures = json.loads((out / "report.json").read_text())["figures"]
    tables = json.loads((out / "report.json").read_text())["tables"]
    probe = tmp_path / "probe.html"
    probe.write_text(html.replace("<head>", "<head>\n" + PROBE, 1), encoding="utf-8")
    shot = tmp_path / "report.png"
    res = _chromium(f"--screenshot={shot}", "--window-size=1200,3000", probe.as_uri())
    assert shot.exists() and shot.stat().st_size > 10_000, res.stderr[-2000:]
    assert shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    dom = _chromium("--dump-dom", probe.as_uri())
    match = re.search(r'<pre id="__probe">(.*?)</pre>', dom.stdout, re.S)
    assert match, dom.stderr[-2000:]
    result = json.loads(match.group(1).replace("&quot;", '"').replace("&amp;", "&"))
    # every figure of report.json is on the page and decoded (a broken base64 PNG has width 0)
    assert len(result["images"]) == len(figures) >= 3
    for im in result["images"]:
        assert im["complete"] and im["width"] > 0 and im["height"] > 0, im
    # every table of report.json is on the page with all its rows
    by_id = {t["id"]: t for t in result["tables"]}
    assert set(by_id) == {f"table-{k}" for k in tables}
    for key, table in tables.items():
        assert by_id[f"table-{key}"]["rows"] == len(table["rows"]) > 0, key
    assert result["errors"] == []
    console = [line for line in dom.stderr.splitlines() if "CONSOLE" in line and "ERROR" in line.upper()]
    assert console == []
    # the images' pixel sizes are those of the PNG files beside the report
    import struct

    for im in result["images"]:
        png = out / figures[im["id"].removeprefix("figure-")]["png"]
        w, h = struct.unpack(">II", png.read_bytes()[16:24])
        assert (im["width"], im["height"]) == (w, h)
