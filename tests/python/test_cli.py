"""`flexarm run` on bad input and on the ways a run can end: temporary folders
unique and always removed, no abort on absurd options, SSD connectors checked against the
FMUs, archive sources confined to the archive, and clear messages."""

import os
import pathlib
import re
import signal
import subprocess
import time
import zipfile

import pytest

from conftest import ROOT, run

FLEXARM = ROOT / "target" / "release" / "flexarm"
SCENARIOS = ROOT / "scenarios"
SSP = ROOT / "target" / "ssp"
FMUS = ROOT / "target" / "fmus"
FIG4 = SCENARIOS / "deluca-fig4.ssd"


def flexarm(tmp_path, *args, tmpdir=None, cache="off"):
    # The unpack cache off by default here: these tests watch the temporary folders.
    env = dict(os.environ, FLEXARM_CACHE_DIR=str(cache))
    if tmpdir is not None:
        env["TMPDIR"] = str(tmpdir)
    return run([FLEXARM, "run", *args, "-q", "-o", tmp_path / "out.csv"], env=env)


def refused(tmp_path, *args):
    r = flexarm(tmp_path, *args)
    assert r.returncode == 1, (r.returncode, r.stderr)
    assert "panicked" not in r.stderr and "memory allocation" not in r.stderr, r.stderr
    assert r.stderr.startswith("flexarm: error: ") and r.stderr.count("\n") <= 3, r.stderr
    return r.stderr


def ssp_with(tmp_path, name, ssd_text, fmus=("DeLucaSicilianoArm", "JointTrajectory", "InversionFeedback")):
    path = tmp_path / name
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("SystemStructure.ssd", ssd_text)
        for f in fmus:
            z.write(FMUS / f"{f}.fmu", f"resources/{f}.fmu")
    return path


def fig4_text():
    return FIG4.read_text().replace("../target/fmus/", "resources/")


@pytest.mark.parametrize("outcome", ["success", "error"])
def test_temporary_folders_are_removed_on_every_exit(tmp_path, outcome):
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    args = [SSP / "deluca-fig4.ssp", "--stop", "0.5"]
    if outcome == "error":
        args += ["--set", "arm.link[2].EI=-1"]
    r = flexarm(tmp_path, *args, tmpdir=tmp)
    assert (r.returncode == 0) == (outcome == "success"), r.stderr
    assert list(tmp.iterdir()) == []


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_temporary_folders_are_removed_on_a_signal(tmp_path, sig):
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    env = dict(os.environ, TMPDIR=str(tmp), FLEXARM_CACHE_DIR="off")
    # Khorrami's PD loop at 5 us: long enough to be interrupted while running.
    p = subprocess.Popen([FLEXARM, "run", SSP / "khorrami-fig3-pd.ssp", "-q", "-o", tmp_path / "out.csv"],
                         env=env, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 20
    while time.time() < deadline and len(list(tmp.iterdir())) < 3:
        time.sleep(0.02)
    assert len(list(tmp.iterdir())) >= 3, "the archive and its FMUs were unpacked"
    time.sleep(0.2)
    p.send_signal(sig)
    _, err = p.communicate(timeout=20)
    assert p.returncode == 130, (p.returncode, err)
    assert list(tmp.iterdir()) == [], list(tmp.iterdir())


def test_fmus_are_unpacked_once_into_the_cache(tmp_path):
    """With the cache on, a run leaves its FMUs unpacked in the cache (one folder per
    content) and nothing in the temporary folder; a second run reuses them."""
    tmp, cache = tmp_path / "tmp", tmp_path / "cache"
    tmp.mkdir()
    for _ in range(2):
        r = flexarm(tmp_path, SSP / "deluca-fig4.ssp", "--stop", "0.2", tmpdir=tmp, cache=cache)
        assert r.returncode == 0, r.stderr
        assert list(tmp.iterdir()) == []
        entries = sorted(p.name for p in cache.iterdir() if p.is_dir() and p.name != "index")
        assert len(entries) == 3, entries  # arm, reference, controller
        for e in entries:
            assert (cache / e / "modelDescription.xml").exists()


def test_two_archives_of_the_same_name_never_mix(tmp_path):
    """A stale unpack folder was reused when a process id repeated (containers). Unique
    folders make that impossible; this guards the other way to get it wrong, an unpack or a
    cache keyed by the archive's name rather than its content."""
    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir()
    b.mkdir()
    fast = ssp_with(a, "fig.ssp", fig4_text())
    slow = ssp_with(b, "fig.ssp", fig4_text().replace('<ssv:Real value="8.0"/>', '<ssv:Real value="4.0"/>'))
    outs = []
    for archive in (fast, slow):
        r = run([FLEXARM, "run", archive, "-q", "--stop", "1", "-o", archive.with_suffix(".csv")],
                env=dict(os.environ, FLEXARM_CACHE_DIR=str(tmp_path / "cache")))
        assert r.returncode == 0, r.stderr
        outs.append(archive.with_suffix(".csv").read_text())
    assert outs[0] != outs[1], "the second archive ran the first's system"


def test_absurd_output_is_refused_not_aborted(tmp_path):
    err = refused(tmp_path, FIG4, "--step", "1e-12", "--output-interval", "1e-12")
    assert "rows" in err and "--max-rows" in err, err
    # With a large enough limit the same request is checked, not allocated up front.
    err = refused(tmp_path, FIG4, "--step", "1e-320")
    assert "too small" in err and len(err) < 300, err


def test_results_stream_to_the_file(tmp_path):
    r = flexarm(tmp_path, FIG4, "--stop", "2", "--output-interval", "0.001")
    assert r.returncode == 0, r.stderr
    lines = (tmp_path / "out.csv").read_text().splitlines()
    assert len(lines) == 2002 and lines[0].startswith('"time"')


def test_clear_messages_for_bad_numbers(tmp_path):
    assert "output interval must be > 0, got -1.0" in refused(tmp_path, FIG4, "--output-interval=-1")
    err = refused(tmp_path, FIG4, "--step", "-0.001")
    assert "step -0.001" in err and "must be > 0" in err, err
    err = refused(tmp_path, FIG4, "--stop", "-5")
    assert "stop after the start" in err, err


@pytest.mark.parametrize("edit,message", [
    (('name="joint[1].torque" kind="input"', 'name="joint[1].force" kind="input"'),
     "connector 'joint[1].force': the FMU DeLucaSicilianoArm has no variable 'joint[1].force'"),
    (('name="joint[1].angle" kind="output"><ssc:Real/>', 'name="joint[1].angle" kind="output"><ssc:Integer/>'),
     "connector 'joint[1].angle': declared type ssc:Integer, but the FMU's variable is Real"),
    (('name="joint[1].angle" kind="output"', 'name="joint[1].angle" kind="sideways"'),
     "connector 'joint[1].angle': kind 'sideways' is not one of"),
    (('name="joint[1].angle" kind="output"', 'name="joint[1].angle" kind="input"'),
     "declared kind 'input', but the FMU's variable is a output"),
])
def test_connectors_are_checked_against_the_fmu(tmp_path, edit, message):
    text = FIG4.read_text()
    assert text.count(edit[0]) >= 1, edit[0]
    bad = tmp_path / "bad.ssd"
    bad.write_text(text.replace(edit[0], edit[1], 1).replace("../target/fmus/", str(FMUS) + "/"))
    err = refused(tmp_path, bad)
    assert message in err, err
    assert str(bad) in err and "component '" in err, err


def test_archive_sources_stay_inside_the_archive(tmp_path):
    outside = tmp_path / "x.fmu"
    outside.write_bytes((FMUS / "DeLucaSicilianoArm.fmu").read_bytes())
    for source in ["../../../x.fmu", str(outside), "resources/../../x.fmu"]:
        text = fig4_text().replace('source="resources/DeLucaSicilianoArm.fmu"', f'source="{source}"')
        archive = ssp_with(tmp_path, "escape.ssp", text)
        err = refused(tmp_path, archive)
        assert f"source '{source}' is outside the archive" in err, err


def test_check_runs_nothing_and_list_variables_describes_the_system(tmp_path):
    """`--check` and `--list-variables`, what flexarm-sweep asks before a sweep: the answers
    are the system's own (every variable once, with its model description's causality), and a
    check writes no results."""
    import json

    r = run([FLEXARM, "run", SSP / "deluca-fig5.ssp", "--list-variables"])
    assert r.returncode == 0, r.stderr
    listed = [json.loads(line) for line in r.stdout.splitlines()]
    names = [v["name"] for v in listed]
    assert len(names) == len(set(names))
    by_name = {v["name"]: v for v in listed}
    assert by_name["arm.joint[2].angle"]["causality"] == "output"
    assert by_name["controller.joint[2].kp"]["causality"] == "parameter"
    assert by_name["arm.payload.mass"]["type"] == "Real"
    out = tmp_path / "out.csv"
    ok = [FLEXARM, "run", SSP / "deluca-fig5.ssp", "--check", "-o", out, "--stop", "2",
          "--metric", "rms(arm.link[2].tip.deflection, after=1.5, before=2)"]
    r = run(ok)
    assert r.returncode == 0 and r.stdout.startswith("ok: "), r.stderr
    assert not out.exists(), "a check runs nothing"
    for extra, message in [(["--set", "arm.payload.mass=-1"], "outside"),
                           (["--metric", "rms(arm.nosuch)"], "nosuch"),
                           (["--metric", "rms(arm.joint[2].angle, after=2)"], "after=2"),
                           (["--metric", "rms(arm.joint[2].angle, after=1, before=0.5)"], "before")]:
        r = run(ok + extra)
        assert r.returncode == 1 and message in r.stderr, (extra, r.stderr)


def test_a_bundles_own_parameter_sets_and_another_set(tmp_path):
    """`--parameters INSTANCE=SET.ssv`: a bundle's own sets (its resources/<instance>.ssv)
    reproduce its run to the byte; a changed set is the same as the `--set` it stands for; a set
    of instance.variable names needs no INSTANCE=; a bad set is one line naming the file."""
    bundle = SSP / "khorrami-fig4-outer.ssp"
    with zipfile.ZipFile(bundle) as z:
        own = [n for n in z.namelist() if n.endswith(".ssv")]
        z.extractall(tmp_path / "bundle", own)
    assert {"resources/reference.ssv", "resources/controller.ssv", "resources/outer.ssv"} <= set(own)

    def csv(*args):
        out = tmp_path / f"run{len(list(tmp_path.glob('run*.csv')))}.csv"
        r = run([FLEXARM, "run", bundle, "-q", "--stop", "1", "-o", out, *args])
        assert r.returncode == 0, r.stderr
        return out.read_bytes()
    plain = csv()
    sets = [f"{pathlib.Path(n).stem}={tmp_path / 'bundle' / n}" for n in own]
    assert csv(*[a for s in sets for a in ("--parameters", s)]) == plain
    outer = (tmp_path / "bundle" / "resources" / "outer.ssv").read_text()
    gain = re.search(r'name="joint\[1\]\.gain"><ssv:Real value="([^"]+)"', outer).group(1)
    halved = tmp_path / "halved.ssv"
    halved.write_text(outer.replace(f'value="{gain}"', f'value="{float(gain) / 2!r}"', 1))
    changed = csv("--parameters", f"outer={halved}")
    assert changed != plain
    assert changed == csv("--set", f"outer.joint[1].gain={float(gain) / 2!r}")
    system_level = tmp_path / "system.ssv"
    system_level.write_text(halved.read_text().replace('name="joint[', 'name="outer.joint['))
    assert csv("--parameters", str(system_level)) == changed
    (tmp_path / "bad.ssv").write_text("<Parameters/>")
    err = refused(tmp_path, bundle, "--parameters", f"outer={tmp_path / 'bad.ssv'}")
    assert "bad.ssv" in err and "not an SSP parameter set" in err, err
    err = refused(tmp_path, bundle, "--parameters", f"outer={tmp_path / 'none.ssv'}")
    assert "none.ssv" in err and "cannot read" in err, err
