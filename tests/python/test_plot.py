"""`flexarm plot` (issue 47): columns of result CSVs against time, several files overlaid, one
panel per unit read from our model descriptions; and the report as a web page
(out/reproduce/index.html) rendered in headless Chromium: every image loads, no console
error, the screenshot is not blank."""

import json
import re
import shutil
import subprocess

import numpy as np
import pytest
from PIL import Image

from conftest import ROOT, run

FLEXARM = ROOT / "target" / "release" / "flexarm"
REPORT = ROOT / "out" / "reproduce"


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    d = tmp_path_factory.mktemp("plot")
    paths = []
    for name, extra in (("cs.csv", []), ("me.csv", ["--coupling", "continuous"])):
        r = run([FLEXARM, "run", ROOT / "scenarios" / "deluca-fig4.ssd", "-q", "--stop", "2", "-o", d / name] + extra)
        assert r.returncode == 0, r.stderr
        paths.append(d / name)
    return paths


def drawn(png):
    """The picture's size and how many of its pixels are not white."""
    a = np.asarray(Image.open(png).convert("RGB"))
    return a.shape, int((a.min(axis=2) < 250).sum())


def test_plot_draws_columns_of_several_files_one_panel_per_unit(results, tmp_path):
    r = run([FLEXARM, "plot", *results, "-c", "arm.joint[1].angle", "-c", "arm.joint[2].angle",
             "-c", "controller.joint[1].torque", "-o", "fig.png"], cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    # The units come from the arm's and the controller's model descriptions.
    assert r.stdout.strip() == f"wrote fig.png (panels: [rad] 4, [N.m] 2)"
    (h, w, _), ink = drawn(tmp_path / "fig.png")
    assert (w, h) == (900, 40 + 2 * 260)
    assert ink > 0.02 * w * h


def test_plot_takes_fmpy_results_too(tmp_path):
    from fmpy import simulate_fmu, write_csv
    res = simulate_fmu(str(ROOT / "target" / "fmus" / "DeLucaSicilianoArm.fmu"), stop_time=0.5,
                       output=["joint[1].angle", "link[2].tip.deflection"])
    write_csv(str(tmp_path / "fmpy.csv"), res)
    r = run([FLEXARM, "plot", "fmpy.csv", "-c", "joint[1].angle", "-c", "link[2].tip.deflection"], cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "wrote plot.png (panels: [rad] 1, [m] 1)"


def test_plot_says_what_is_wrong_in_one_line(results, tmp_path):
    r = run([FLEXARM, "plot", results[0], "-c", "arm.nothing"], cwd=tmp_path)
    assert r.returncode != 0 and len(r.stderr.strip().splitlines()) == 1
    assert "no file has a column 'arm.nothing'" in r.stderr
    (tmp_path / "bad.csv").write_text("a,b\n1,2\n")
    r = run([FLEXARM, "plot", "bad.csv", "-c", "b"], cwd=tmp_path)
    assert r.returncode != 0 and "the first column must be 'time'" in r.stderr
    r = run([FLEXARM, "plot", "absent.csv", "-c", "b"], cwd=tmp_path)
    assert r.returncode != 0 and "cannot read absent.csv" in r.stderr


# --- the report as a web page -------------------------------------------------------------------

PROBE = """<script>
window.__errors = [];
window.addEventListener('error', e => window.__errors.push(String(e.message || e.target.src)), true);
window.addEventListener('load', () => {
  const imgs = [...document.images];
  const bad = imgs.filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.getAttribute('src'));
  const out = document.createElement('pre');
  out.id = 'probe';
  out.textContent = JSON.stringify({images: imgs.length, bad: bad, errors: window.__errors});
  document.body.appendChild(out);
});
</script>"""


def chromium():
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        pytest.fail("chromium is missing: tools/setup.sh installs Debian's chromium")
    return exe


def headless(page, *args):
    return subprocess.run([chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                           "--allow-file-access-from-files", "--enable-logging=stderr", "--v=0",
                           "--virtual-time-budget=20000", *args, page.as_uri()],
                          capture_output=True, text=True, timeout=180)


def test_the_report_page_renders_every_image_in_headless_chromium(tmp_path):
    page = REPORT / "index.html"
    assert page.exists(), "out/reproduce/index.html is missing: tools/test.sh runs reproduce first"
    html = page.read_text()
    assert "<script" not in html and "http" not in re.sub(r'href="https?://[^"]*"', "", html)
    # The page as it is, plus a probe that reports what loaded, beside the report's files.
    probe = REPORT / ".probe-index.html"
    probe.write_text(html.replace("</body>", PROBE + "</body>"))
    try:
        r = headless(probe, "--dump-dom")
    finally:
        probe.unlink()
    m = re.search(r'<pre id="probe">(.*?)</pre>', r.stdout, re.S)
    assert m, r.stderr[-2000:]
    seen = json.loads(m.group(1).replace("&quot;", '"'))
    assert seen["bad"] == [] and seen["errors"] == [], seen
    # 9 figures, 9 animations and the EI study's figure.
    assert seen["images"] >= 19, seen
    assert "CONSOLE" not in r.stderr, [l for l in r.stderr.splitlines() if "CONSOLE" in l]
    shot = tmp_path / "page.png"
    r = headless(page, f"--screenshot={shot}", "--window-size=1200,2400")
    assert shot.exists(), r.stderr[-2000:]
    (h, w, _), ink = drawn(shot)
    assert ink > 0.02 * w * h, "the screenshot is blank"
