"""The black-box robustness suites over every packaged FMU, one driver process per FMU and one
forked child per case: robustness.py on the FMI 2.0 archives, robustness3.py on the FMI 3.0
ones. Prints the summary table; writes it to out/robustness-summary.md."""

import json
import sys

import pytest

from conftest import ALL, ROOT, fmu_path, run

RESULTS = {}
RESULTS3 = {}


@pytest.mark.parametrize("name", ALL)
def test_every_case_is_handled_without_crash_or_hang(name, tmp_path):
    env_state = tmp_path / f"{name}.state"
    previous = [r for r in RESULTS.values()]
    env = {"ROBUSTNESS_STATE_FILE": str(env_state), "PATH": "/usr/bin:/bin"}
    if previous:
        env["ROBUSTNESS_FOREIGN_STATE"] = previous[-1]["state_file"]
    r = run([sys.executable, "robustness.py", fmu_path(name)], cwd=ROOT / "tests" / "python", env=env)
    assert r.returncode == 0, r.stderr
    report = json.loads(r.stdout.splitlines()[-1])
    report["state_file"] = str(env_state)
    RESULTS[name] = report
    bad = {k: v["outcome"] for k, v in report["cases"].items() if v["outcome"] != "ok"}
    assert not bad, bad
    s = report["summary"]
    assert s["crashes"] == 0 and s["hangs"] == 0 and s["cases"] >= 40


@pytest.mark.parametrize("name", ALL)
def test_fmi3_every_case_is_handled_without_crash_or_hang(name):
    r = run([sys.executable, "robustness3.py", fmu_path(name, 3)], cwd=ROOT / "tests" / "python",
            env={"PATH": "/usr/bin:/bin"})
    assert r.returncode == 0, r.stderr
    report = json.loads(r.stdout.splitlines()[-1])
    RESULTS3[name] = report
    bad = {k: v["outcome"] for k, v in report["cases"].items() if v["outcome"] != "ok"}
    assert not bad, bad
    s = report["summary"]
    assert s["crashes"] == 0 and s["hangs"] == 0 and s["cases"] >= 40


def test_summary_table():
    if len(RESULTS) != len(ALL) or len(RESULTS3) != len(ALL):
        pytest.skip("the per-FMU runs did not all complete")
    lines = ["| FMU | FMI | cases | errors returned | passed | failed | crashes | hangs |",
             "|---|---|---|---|---|---|---|---|"]
    total = {"cases": 0, "errors_returned": 0, "passed": 0, "failed": 0, "crashes": 0, "hangs": 0}
    for version, results in (("2.0", RESULTS), ("3.0", RESULTS3)):
        for name in ALL:
            s = results[name]["summary"]
            lines.append(f"| {name} | {version} | {s['cases']} | {s['errors_returned']} | {s['passed']} | {s['failed']} | {s['crashes']} | {s['hangs']} |")
            for k in total:
                total[k] += s[k]
    lines.append(f"| all | both | {total['cases']} | {total['errors_returned']} | {total['passed']} | {total['failed']} | {total['crashes']} | {total['hangs']} |")
    table = "\n".join(lines)
    print("\n" + table)
    out = ROOT / "out"
    out.mkdir(exist_ok=True)
    (out / "robustness-summary.md").write_text(table + "\n")
    assert total["crashes"] == 0 and total["hangs"] == 0 and total["failed"] == 0
    # docs/robustness.md quotes this table: it must be this run's (a drifted quote fails).
    doc = (ROOT / "docs" / "robustness.md").read_text()
    assert table in doc, "docs/robustness.md's summary table is not this run's: copy out/robustness-summary.md"
