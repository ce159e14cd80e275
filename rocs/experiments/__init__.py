"""The experiments, one spec each, in one registry that every layer iterates.

An :class:`ExperimentSpec` gathers what the rest of RoCS needs to know of one experiment:
its data class, its controller (a control loop over a robot,
:mod:`acquisition.experiments`), its extractor (:mod:`rocs.extraction`), how its data go
into a raw file (:mod:`acquisition.raw`) and into a bag (:mod:`acquisition.ros.codecs`),
and which other experiments' results it needs (rigidity needs the visual experiment's
height). The properties it measures are the physical properties whose ``experiment`` is
its name (:mod:`rocs.core.definitions`).

:data:`EXPERIMENTS` holds the specs in acquisition order: the four of the paper
(:mod:`rocs.experiments.builtin`) and any registered after them. An experiment runs
after the ones it needs, and its seed (:func:`seed_for`) depends on its place in the
order, so the paper's four keep their seeds whatever is added.

This package sits with the pipeline: it is the one place that joins acquisition and
extraction, and the layers below get what they need of it handed in.
"""

from rocs.experiments.registry import EXPERIMENTS, ExperimentRegistry, ExperimentSpec, extract, inputs_for, load_raw, run, save_raw, seed_for
from rocs.experiments import builtin  # noqa: F401  registers the paper's four first

__all__ = ["EXPERIMENTS", "ExperimentRegistry", "ExperimentSpec", "extract", "inputs_for", "load_raw", "run", "save_raw", "seed_for"]
