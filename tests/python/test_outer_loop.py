"""Khorrami & Zheng's Fig. 4 claims with our own outer-loop design, through the master: the
designed gain at least halves the RMS tip deflection after the manoeuvre against the inner loop
alone, nominal and with the 10 % payload; the design's y is what the FMU measures."""

import json


from conftest import ROOT, run

FLEXARM = ROOT / "target" / "release" / "flexarm"
SCENARIOS = ROOT / "scenarios"
RMS = "rms(arm.link[2].tip.deflection, after=1.5)"


def rms(tmp_path, scenario):
    cases = tmp_path / "one.csv"
    cases.write_text("case\nx\n")
    out = tmp_path / f"{scenario}.csv"
    r = run([FLEXARM, "run", SCENARIOS / f"{scenario}.ssd", "--cases", cases, "--metric", RMS, "-q", "-o", out])
    assert r.returncode == 0, r.stderr
    return float(out.read_text().splitlines()[1].split(",")[-1])


def test_the_designed_outer_loop_at_least_halves_the_vibration(tmp_path):
    inner = rms(tmp_path, "khorrami-fig3-inner")
    outer = rms(tmp_path, "khorrami-fig4-outer")
    payload = rms(tmp_path, "khorrami-fig4-payload")
    print(f"RMS after 1.5 s: inner {inner * 100:.2f} cm, + outer {outer * 100:.2f} cm, with payload {payload * 100:.2f} cm")
    assert outer < 0.5 * inner
    assert payload < 0.5 * inner


def test_the_scenario_measures_what_the_design_assumed():
    r = run([FLEXARM, "design-outer-loop", "--json"])
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["converged"] and all(re < 0 for re, _ in d["eigenvalues"])
    text = (SCENARIOS / "khorrami-fig4-outer.ssd").read_text()
    for i, (k, w) in enumerate(zip(d["K"], d["rateWeights"]), start=1):
        assert f'<ssv:Parameter name="joint[{i}].gain"><ssv:Real value="{float(f"{k:.3e}")!r}"/>' in text, k
        assert f'<ssv:Parameter name="joint[{i}].rateWeight"><ssv:Real value="{w!r}"/>' in text, w
    # ... and the joint rates reach the outer loop.
    for i in (1, 2):
        assert f'startElement="arm" startConnector="joint[{i}].rate" endElement="outer" endConnector="joint[{i}].rate"' in text
