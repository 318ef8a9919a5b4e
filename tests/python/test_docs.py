"""The documents as a user reads them, checked like `cargo test --doc` checks Rust: every
command block of README.md, docs/*.md, python/README.md and fmu-export/README.md runs as written
(or carries a `<!-- docs-test: skip (reason) -->` marker on the line before it, saying why not),
every repository path they name exists, every `flexarm` option they show exists in that
command's `--help`, and the README's quoted results are the report's.

Commands run in a scratch folder that links to the repository's files (so that what they write
lands there), with `cargo run --release -p flexarm-tools --` replaced by the binary that command
builds (`target/release/flexarm`, already built: cargo would rebuild the tree for a new path).
"""

import os
import re
import shlex
import subprocess
import sys

import pytest

from conftest import ROOT

DOCS = [ROOT / "README.md", ROOT / "python" / "README.md", ROOT / "fmu-export" / "README.md",
        *sorted((ROOT / "docs").glob("*.md"))]
FLEXARM = ROOT / "target" / "release" / "flexarm"
CARGO_RUN = "cargo run --release -p flexarm-tools --"
SKIP = re.compile(r"<!-- docs-test: skip \((.+)\) -->")
SHELL_START = ("cargo ", "tools/", ".venv/bin/", "flexarm ", "target/release/", "python ", "pip ")


def blocks(path):
    """(line, language, text, skip reason) of every fenced or indented code block."""
    lines = path.read_text().split("\n")
    out, k = [], 0
    while k < len(lines):
        line = lines[k]
        before = next((lines[j] for j in range(k - 1, -1, -1) if lines[j].strip()), "")
        skip = SKIP.search(before)
        if line.startswith("```"):
            lang, start, k = line[3:].strip(), k, k + 1
            body = []
            while k < len(lines) and not lines[k].startswith("```"):
                body.append(lines[k])
                k += 1
            out.append((start + 1, lang, "\n".join(body), skip and skip.group(1)))
        elif line.startswith("    ") and not before.startswith(("    ", "-", "|")) and (k == 0 or not lines[k - 1].strip()):
            start, body = k, []
            while k < len(lines) and (lines[k].startswith("    ") or not lines[k].strip()):
                body.append(lines[k][4:])
                k += 1
            text = "\n".join(body).strip()
            if text.startswith(SHELL_START):
                out.append((start + 1, "sh", text, skip and skip.group(1)))
            continue
        k += 1
    return out


def commands(text):
    """The command lines of a shell block, continuations joined, comments dropped."""
    joined = re.sub(r"\\\n\s*", " ", text)
    for line in joined.split("\n"):
        line = line.split("  #")[0].strip()
        if line and not line.startswith("#"):
            yield line


def is_shell(lang, text):
    return lang in ("sh", "bash", "console", "shell") or (lang == "" and text.strip().startswith(SHELL_START))


ALL_BLOCKS = [(p, *b) for p in DOCS for b in blocks(p)]
RUN = [b for b in ALL_BLOCKS if is_shell(b[2], b[3]) or b[2] == "python"]


def block_id(b):
    return f"{b[0].relative_to(ROOT)}:{b[1]}"


@pytest.fixture(scope="module")
def scratch(tmp_path_factory):
    """A folder whose entries link to the repository's (the sweep specs copied: their results
    are written beside them)."""
    d = tmp_path_factory.mktemp("docs")
    for entry in ROOT.iterdir():
        if entry.name in (".git", "sweeps"):
            continue
        (d / entry.name).symlink_to(entry)
    (d / "sweeps").mkdir()
    for f in (ROOT / "sweeps").glob("*.toml"):
        (d / "sweeps" / f.name).write_text(f.read_text())
    return d


def test_every_block_that_does_not_run_says_why():
    assert RUN, "the documents have command blocks"
    for b in ALL_BLOCKS:
        if b[4] is not None:
            assert len(b[4]) > 10, f"{block_id(b)}: a skip needs its reason"


@pytest.mark.parametrize("b", RUN, ids=block_id)
def test_the_block_runs_as_written(b, scratch):
    path, line, lang, text, skip = b
    if skip:
        pytest.skip(skip)
    assert FLEXARM.exists(), "build the binary first (tools/test.sh does)"
    env = {**os.environ, "PATH": f"{ROOT / '.venv' / 'bin'}:{os.environ['PATH']}"}
    if lang == "python":
        r = subprocess.run([sys.executable, "-c", text], cwd=scratch, capture_output=True, text=True,
                           timeout=600, env=env)
        assert r.returncode == 0, f"{block_id(b)}:\n{r.stderr[-2000:]}"
        return
    for cmd in commands(text):
        cmd = cmd.replace(CARGO_RUN, str(FLEXARM))
        r = subprocess.run(["bash", "-c", cmd], cwd=scratch, capture_output=True, text=True, timeout=600,
                           env=env)
        assert r.returncode == 0, f"{block_id(b)}: `{cmd}` exited {r.returncode}:\n{r.stderr[-2000:]}"


# --- paths ---------------------------------------------------------------------------------

TOP = {p.name for p in ROOT.iterdir()} - {".git", "target", "out"}
TOKEN = re.compile(r"`([^`\s]+)`")
LINK = re.compile(r"\]\(([^)#\s]+)(#[^)]*)?\)")


def named_paths(path):
    """Repository paths a document names: backticked paths under a top-level entry of the
    repository, and the targets of its relative links."""
    text = path.read_text()
    for m in TOKEN.finditer(text):
        t = m.group(1).rstrip(".,:;")
        first = t.split("/")[0]
        if "/" in t and first in TOP and not re.search(r"[<>*{}$\[\]]|\.\.\.", t):
            yield t, ROOT / t
    for m in LINK.finditer(text):
        t = m.group(1)
        if not t.startswith(("http://", "https://", "mailto:")):
            yield t, (path.parent / t)


def generated(path):
    """An output the repository ignores (a sweep's results, say): named, not committed."""
    return subprocess.run(["git", "check-ignore", "-q", path], cwd=ROOT).returncode == 0


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_path_named_exists(doc):
    missing = sorted({t for t, p in named_paths(doc) if not p.exists() and not generated(p)})
    assert not missing, f"{doc.relative_to(ROOT)} names paths that are not in the repository: {missing}"


# --- options -------------------------------------------------------------------------------

INLINE = re.compile(r"`((?:flexarm|cargo run --release -p flexarm-tools --) [^`]+)`", re.S)


def flexarm_invocations(doc):
    """(subcommand, options) of every flexarm command a document shows, in blocks and inline."""
    text = doc.read_text()
    found = [m.group(1) for m in INLINE.finditer(text)]
    for _, lang, body, _ in blocks(doc):
        if is_shell(lang, body):
            found.extend(commands(body))
    for cmd in found:
        cmd = re.sub(r"\s+", " ", cmd.replace(CARGO_RUN, "flexarm").replace(str(FLEXARM), "flexarm"))
        for part in cmd.split("|"):
            words = part.split()
            if not words or words[0] not in ("flexarm", "target/release/flexarm"):
                continue
            sub = next((w for w in words[1:] if not w.startswith("-")), None)
            opts = {w.split("=")[0].strip("[]") for w in words if w.startswith(("--", "[--"))}
            yield sub, {o for o in opts if re.fullmatch(r"--[a-z][a-z0-9-]*", o)}


HELP = {}


def help_text(sub):
    if sub not in HELP:
        args = [FLEXARM, *([sub] if sub else []), "--help"]
        HELP[sub] = subprocess.run(args, capture_output=True, text=True).stdout
    return HELP[sub]


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_flexarm_option_shown_exists(doc):
    subs = set(re.findall(r"^  ([a-z][a-z-]+) ", help_text(None), re.M))
    for sub, opts in flexarm_invocations(doc):
        if sub is None or sub not in subs:
            continue
        h = help_text(sub)
        unknown = sorted(o for o in opts if not re.search(re.escape(o) + r"\b", h))
        assert not unknown, f"{doc.relative_to(ROOT)}: `flexarm {sub}` has no {unknown}"


# --- the README's results --------------------------------------------------------------------

def test_the_readme_quotes_the_report():
    """The README's table rows are the report's, verbatim; every other number in that part
    appears in the report too."""
    report = ROOT / "out" / "reproduce" / "report.md"
    assert report.exists(), "out/reproduce/report.md is missing: tools/test.sh runs reproduce first"
    rep = report.read_text()
    readme = (ROOT / "README.md").read_text()
    part = readme.split("<!-- docs-test: rows from out/reproduce/report.md -->")[1]
    table, prose = part.split("<!-- docs-test: end -->")
    rows = [l for l in table.split("\n") if l.startswith("|")]
    assert len(rows) > 5
    for row in rows:
        assert row in rep, f"README row not in the report: {row}"
    quoted = prose.strip().split("\n\n")[0]  # the paragraph that discusses the table
    for number in re.findall(r"(?<![\w.])\d+\.\d+(?![\w.])", quoted):
        assert number in rep, f"README quotes {number}, which the report does not have"


def test_shlex_parses_every_command():
    """Every command line is valid shell (quotes closed)."""
    for b in RUN:
        if is_shell(b[2], b[3]):
            for cmd in commands(b[3]):
                shlex.split(cmd)


# --- numbers the docs copy from the tools --------------------------------------------------

def test_the_frequency_table_is_what_flexarm_modes_prints():
    """docs/model-notes.md's flexarm column and modal stiffnesses are `flexarm modes`' output."""
    out = subprocess.run([FLEXARM, "modes", "--arm", "DeLucaSicilianoArm"], capture_output=True, text=True).stdout
    rows = re.findall(r"^\s+(\d+)\s+(\d+)\s+([\d.]+)\s+([\d.]+)\s*$", out, re.M)
    assert len(rows) == 4, out
    doc = (ROOT / "docs" / "model-notes.md").read_text()
    for link, mode, freq, k in rows:
        assert re.search(rf"^\| {link}, {mode} \| [\d.]+ \| {re.escape(freq)} \|", doc, re.M), (link, mode, freq)
        assert k in doc, f"modal stiffness {k} is not quoted"


def test_the_design_table_is_what_the_design_tool_prints():
    """docs/controllers.md's table of designs is `flexarm design-outer-loop --table`'s, row for
    row (the bold marks of the default aside)."""
    out = subprocess.run([FLEXARM, "design-outer-loop", "--table", "--compare=-0.0652,-9.4429"],
                         capture_output=True, text=True).stdout
    rows = [l for l in out.split("\n") if l.startswith("|")]
    assert len(rows) == 18, out
    doc = (ROOT / "docs" / "controllers.md").read_text().replace("**", "")
    missing = [r for r in rows if r not in doc]
    assert not missing, f"docs/controllers.md lacks the tool's rows: {missing}"


# --- the results docs/sweeps.md quotes -----------------------------------------------------

def words(text):
    """The text with every run of whitespace one space: prose wraps where it likes."""
    return " ".join(text.split())


def test_the_sweep_results_quoted_are_the_sweeps(scratch):
    """docs/sweeps.md's "What they show here": the numbers are those of the two shipped sweeps
    that its command block ran above (their parquet files in the scratch folder), and of the EI
    study in out/reproduce/report.md."""
    import math
    import pyarrow.parquet as pq

    found = {s: scratch / "sweeps" / f"{s}.parquet" for s in ("khorrami-payload", "deluca-mismatch")}
    for path in found.values():
        assert path.exists(), f"{path.name} is missing: the sweeps block of docs/sweeps.md did not run"
    payload = pq.read_table(found["khorrami-payload"]).to_pylist()

    def at(gain, fraction, metric):
        row = next(r for r in payload if math.isclose(r["var:gain_scale"], gain)
                   and math.isclose(r["var:payload_fraction"], fraction))
        assert row["status"] == "ok", row
        return row[metric]
    rms = "rms(arm.link[2].tip.deflection, after=1.5)"
    err = "max_abs(arm.joint[2].angle - reference.joint[2].angle)"
    mismatch = pq.read_table(found["deluca-mismatch"]).to_pylist()
    lost = [r for r in mismatch if r["status"] != "ok"]
    softer = sum(1 for r in lost if r["var:f_ei1"] < 1.0)
    report = (ROOT / "out" / "reproduce" / "report.md").read_text()
    rows = {m.group(1): m.group(2) for m in re.finditer(r"^\| ([+-]\d\.\d) % \| ([^|]+) \|", report, re.M)}
    softest_kept = min(float(k) for k, v in rows.items() if not v.startswith("stops"))
    stops_from = max(float(k) for k, v in rows.items() if v.startswith("stops") and float(k) < softest_kept)
    quotes = [
        f"from {at(0, 0, rms):.3f} m at no payload to {at(0, 0.3, rms):.3f} m at 30 %",
        f"at our designed gain (1) from {at(1, 0, rms):.3f} to {at(1, 0.3, rms):.3f} m",
        f"at twice the gain from {at(2, 0, rms):.3f} to {at(2, 0.3, rms):.3f} m",
        f"({at(1, 0, err):.2f} rad at gain 1, {at(2, 0, err):.2f} rad at gain 2, no payload)",
        f"{len(lost)} of {len(mismatch)} cases diverge",
        f"{softer} of them with a softer first link",
        f"softer than the controller's model by {-stops_from:.1f} % or more loses the arm",
        f"stiffer by 1 % raises the joint 2 error from {float(rows['+0.0'].strip()):.1f} to "
        f"{float(rows['+1.0'].strip()):.0f} deg",
    ]
    text = words((ROOT / "docs" / "sweeps.md").read_text())
    missing = [q for q in quotes if q not in text]
    assert not missing, "docs/sweeps.md should say:\n" + "\n".join(missing)
