"""Sweeps and Monte Carlo studies of flexarm systems on Dask distributed (`flexarm-sweep`)."""

from .cli import plot, sweep
from .spec import Spec, SpecError

__all__ = ["Spec", "SpecError", "sweep", "plot"]
