"""flexarm's FMUs and scenario bundles, ready to simulate.

    >>> import flexarm, fmpy
    >>> flexarm.models()
    ['DeLucaSicilianoArm', 'InnerLoop', ...]
    >>> fmpy.simulate_fmu(flexarm.fmu("DeLucaSicilianoArm", fmi=3), stop_time=1.0)

Each model is an FMU for FMI 2.0 and 3.0 (Co-Simulation and Model Exchange); each scenario a
self-contained SSP bundle (its FMUs inside) that SSP masters (OMSimulator, libcosim, Ecos)
run as it is. The files live in this package's `data/` folder: a path returned here stays
valid while the package is installed.
"""

from pathlib import Path

__all__ = ["fmu", "bundle", "models", "scenarios"]

_DATA = Path(__file__).resolve().parent / "data"
_FOLDERS = {2: "2.0", 3: "3.0"}


def _stems(folder, suffix):
    return sorted(p.stem for p in (_DATA / folder).glob("*" + suffix))


def models():
    """The names of the models (the FMUs' model identifiers), sorted."""
    return _stems("2.0", ".fmu")


def scenarios():
    """The names of the scenario bundles, sorted."""
    return _stems("ssp", ".ssp")


def fmu(name, fmi=2):
    """The path of model `name`'s FMU for FMI version `fmi` (2 or 3)."""
    if fmi not in _FOLDERS:
        raise ValueError(f"fmi must be 2 or 3, not {fmi!r}")
    if name not in models():
        raise ValueError(f"no model {name!r}; the models are {', '.join(models())}")
    return _DATA / _FOLDERS[fmi] / f"{name}.fmu"


def bundle(scenario):
    """The path of the SSP bundle of `scenario`."""
    if scenario not in scenarios():
        raise ValueError(f"no scenario {scenario!r}; the scenarios are {', '.join(scenarios())}")
    return _DATA / "ssp" / f"{scenario}.ssp"
