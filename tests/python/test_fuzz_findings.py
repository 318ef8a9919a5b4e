"""What the fuzzers of tools/fuzz.sh found, each kept as a test (docs/robustness.md,
"Fuzzing"), and the fuzz script's own contract."""

import pathlib

import pytest

from conftest import ROOT, run

BUNDLE = ROOT / "target" / "ssp" / "deluca-fig4.ssp"
HEAD = f'system = "{BUNDLE}"\nmetrics = ["final(arm.joint[1].angle)"]\n'


def spec(tmp_path, text):
    from flexarm_sweep.spec import Spec

    path = tmp_path / "s.toml"
    path.write_text(HEAD + text)
    return lambda: Spec(path).cases()


@pytest.mark.parametrize("text, said", [
    # num = 1e11 asked numpy for 745 GiB (MemoryError, not a SpecError).
    ("[grid]\nx = { start = 0, stop = 1, num = 100000000000 }\n", "more than 1000000 cases"),
    # A product of grids, or samples, as large: refused before anything is expanded.
    ("[grid]\nx = { start = 0, stop = 1, num = 1000 }\ny = { start = 0, stop = 1, num = 1001 }\n",
     "1001000 cases is more than"),
    ("[random]\nsamples = 10000000\nf = { uniform = [0, 1] }\n", "10000000 cases is more than"),
    # 1,500 terms nested past Python's recursion limit (RecursionError).
    ("[grid]\nx = [1.0]\n[set]\n\"arm.payload.mass\" = \"" + "+".join(["x"] * 1500) + "\"\n",
     "more than 400 characters"),
    ("[grid]\nx = [1.0]\n[set]\n\"arm.payload.mass\" = \"" + "(" * 190 + "x" + ")" * 190 + "\"\n", None),
])
def test_a_spec_found_by_fuzzing_is_refused_with_a_spec_error(tmp_path, text, said):
    from flexarm_sweep.spec import SpecError

    cases = spec(tmp_path, text)
    if said is None:
        assert cases()[0][2]["arm.payload.mass"] == 1.0  # deep but legal: evaluated
    else:
        with pytest.raises(SpecError, match=said):
            cases()


def test_the_largest_study_allowed_still_expands(tmp_path):
    cases = spec(tmp_path, "[grid]\nx = { start = 0, stop = 1, num = 1000 }\ny = [1.0, 2.0]\n")
    assert len(cases()) == 2000


def test_fuzz_script_refuses_an_unknown_target():
    r = run([ROOT / "tools" / "fuzz.sh", "1", "nothing"])
    assert r.returncode == 2 and "no target 'nothing'" in r.stderr
