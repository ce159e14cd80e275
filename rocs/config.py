"""One validated model of every RoCS YAML file.

Configuration is data: YAML under ``config/`` is read once, here, into pydantic models;
library code takes these typed values, never dicts. A bad file raises
:class:`~rocs.errors.RocsError` naming the file, the key and what was expected.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from rocs.errors import RocsError
from rocs.properties import ALL, FUNCTIONAL

DEFAULT_CONFIG = Path("config/rocs.yaml")


class _Strict(BaseModel):
    # Unknown keys are typos until proven otherwise.
    model_config = ConfigDict(extra="forbid", frozen=True)


class KnowledgeConfig(_Strict):
    """Parameters of knowledge generation (paper section 3)."""

    seed: int = Field(0, description="seed of k-means initialisation")
    k_default: int = Field(4, ge=1, description="number of qualities per property")
    k: dict[str, int] = Field(default_factory=dict, description="per-property k, overrides k_default")
    aggregation: Literal["mean", "median"] = Field("mean", description="how repetitions of an instance are aggregated")
    scaling: Literal["none", "standard", "minmax"] = Field("none", description="per-dimension scaling before clustering")
    n_init: int = Field(100, ge=1, description="k-means restarts; enough to find the lowest-inertia partition reliably")

    @field_validator("k")
    @classmethod
    def _known_properties(cls, value: dict[str, int]) -> dict[str, int]:
        for name, k in value.items():
            if name not in ALL:
                raise ValueError(f"unknown property {name!r}; expected one of {sorted(ALL)}")
            if k < 1:
                raise ValueError(f"k for {name!r} must be >= 1, got {k}")
        return value

    def k_for(self, prop: str) -> int:
        return self.k.get(prop, self.k_default)


class ExtractionConfig(_Strict):
    """Parameters of property extraction (paper section 2; DESIGN.md)."""

    voxel_leaf: float = Field(0.0025, gt=0, description="voxel-grid leaf size before segmentation, metres")
    ransac_iterations: int = Field(10_000, ge=1, description="maximum RANSAC iterations")
    ransac_threshold: float = Field(0.02, gt=0, description="RANSAC inlier distance, metres")
    normal_agreement: float = Field(0.95, gt=0, le=1, description="share of plane points whose normals must agree for flatness")
    hollowness_min_depth: float = Field(0.01, ge=0, description="h - b below this (metres) sanitizes hollowness to 0")
    effort_limit: float = Field(8.0, gt=0, description="press stops when any joint effort exceeds this, newton-metres")
    seed: int = Field(0, description="seed of RANSAC sampling")


class ExportConfig(_Strict):
    """Parameters of the exporters."""

    base_iri: str = Field("https://rocs.example.org/kb#", description="base IRI of exported RDF")

    @field_validator("base_iri")
    @classmethod
    def _iri_ends_with_separator(cls, value: str) -> str:
        if not value.endswith(("#", "/")):
            raise ValueError("must end with '#' or '/' so that local names can be appended")
        return value


class TaskConfig(_Strict):
    """A task and the functional properties it needs."""

    needs: list[str]

    @field_validator("needs")
    @classmethod
    def _functional(cls, value: list[str]) -> list[str]:
        for name in value:
            if name not in FUNCTIONAL:
                raise ValueError(f"{name!r} is not a functional property; expected one of {sorted(FUNCTIONAL)}")
        return value


class SubstitutionConfig(_Strict):
    """Weights and tasks of ERSATZ-style substitution."""

    physical_weight: int = Field(1, ge=0)
    functional_weight: int = Field(2, ge=0)
    task_weight: int = Field(4, ge=0, description="weight of the functional properties a task needs")
    adequacy: float = Field(0.5, ge=0.0, le=1.0, description="fraction of the missing tool's self-similarity a substitute must reach")
    tasks: dict[str, TaskConfig] = Field(default_factory=dict)


class ProfileConfig(_Strict):
    """How much of the catalog an acquisition profile covers."""

    instances: int | None = Field(None, ge=1, description="instances per class; null for all")
    repetitions: int = Field(10, ge=1)


class AcquisitionConfig(_Strict):
    """Parameters of acquisition on the twin."""

    catalog: Path = Path("config/catalog/household.yaml")
    seed: int = 0
    workers: int = Field(1, ge=1)
    profiles: dict[str, ProfileConfig] = Field(
        default_factory=lambda: {
            "full": ProfileConfig(instances=None, repetitions=10),
            "quick": ProfileConfig(instances=2, repetitions=2),
        }
    )


class EvaluationConfig(_Strict):
    """Parameters of the paper's evaluation (section 4) as ``rocs evaluate report`` runs it."""

    seed: int = Field(0, description="seed of the semantics k-means and of the substitution scenarios")
    semantics_k: list[int] = Field(default_factory=lambda: list(range(2, 12)), description="k of each row of the semantics pyramid")
    substitution_choices: int = Field(5, ge=1, description="available classes drawn for each substitution scenario")

    @field_validator("semantics_k")
    @classmethod
    def _positive_k(cls, value: list[int]) -> list[int]:
        if not value or any(k < 1 for k in value):
            raise ValueError(f"must be a non-empty list of k >= 1, got {value}")
        return value


class RocsConfig(_Strict):
    """The whole of ``config/rocs.yaml``."""

    knowledge: KnowledgeConfig = KnowledgeConfig()
    extraction: ExtractionConfig = ExtractionConfig()
    export: ExportConfig = ExportConfig()
    substitution: SubstitutionConfig = SubstitutionConfig()
    acquisition: AcquisitionConfig = AcquisitionConfig()
    evaluation: EvaluationConfig = EvaluationConfig()

    def digest(self) -> str:
        """A stable hash of the configuration, recorded with every run."""
        return hashlib.sha256(self.canonical_json().encode()).hexdigest()[:16]

    def canonical_json(self) -> str:
        return json.dumps(self.model_dump(mode="json"), sort_keys=True)


def _format_location(loc: tuple) -> str:
    return ".".join(str(part) for part in loc) or "(top level)"


def load_yaml(path: Path) -> object:
    """Read a YAML file, with errors that name the file and the line."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise RocsError(f"{path}: configuration file not found") from None
    except UnicodeDecodeError as exc:
        raise RocsError(f"{path}: not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else "somewhere"
        problem = getattr(exc, "problem", None) or str(exc)
        raise RocsError(f"{path}: malformed YAML at {where}: {problem}") from None


def validate(model: type[BaseModel], data: object, path: Path):
    """Validate ``data`` read from ``path`` into ``model`` with file-and-key errors."""
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise RocsError(f"{path}: expected a mapping at the top level, got {type(data).__name__}")
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        lines = [f"{path}: invalid configuration"]
        for err in exc.errors():
            got = err.get("input")
            got_text = "" if isinstance(got, dict) else f" (got {got!r})"
            lines.append(f"  key {_format_location(err['loc'])}: {err['msg']}{got_text}")
        raise RocsError("\n".join(lines)) from None


def load_config(path: Path | str = DEFAULT_CONFIG) -> RocsConfig:
    """Load and validate ``config/rocs.yaml`` (or another file of the same shape)."""
    path = Path(path)
    return validate(RocsConfig, load_yaml(path), path)
