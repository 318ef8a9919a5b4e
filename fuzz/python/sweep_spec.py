"""The sweep spec reader of flexarm-sweep (python/flexarm_sweep/spec.py), fuzzed with atheris
(libFuzzer for Python): any bytes as a spec file give a Spec and its cases, or a SpecError,
never another exception, a hang or a blow-up of memory.

Run by tools/fuzz.sh with the spec file in target/fuzz/sweeps/, where a seed's
`system = "../target/ssp/<name>.ssp"` names the packaged bundle, as from sweeps/."""

import pathlib
import sys

import atheris
import numpy  # noqa: F401  (imported before, so not instrumented: atheris crashes numpy)

with atheris.instrument_imports(include=["flexarm_sweep"]):
    from flexarm_sweep.spec import Spec, SpecError

SPEC = pathlib.Path(sys.argv.pop(1))


def one(data):
    SPEC.write_bytes(data)
    try:
        Spec(SPEC).cases()
    except SpecError:
        pass


if __name__ == "__main__":
    atheris.Setup(sys.argv, one)
    atheris.Fuzz()
