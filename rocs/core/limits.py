"""Documented bounds on every piece of work a user's input can make arbitrarily large.

Each limit is a key of the configuration's ``limits`` section (``config/rocs.yaml``); the
README's "Limits" section lists them. Reaching one is a :class:`~rocs.core.errors.RocsError`
that names the limit's key, never a silent cut. The YAML limits are constants rather than
keys: they guard reading the configuration file itself.
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

# YAML: the file's size, and the number of nodes once every alias is expanded (a
# "billion laughs" document is a few hundred bytes that expand to 10^9 nodes). A
# generated catalog of 10^4 instances (11 classes x 910) is 2.7 MB and 2.6 * 10^5 nodes.
YAML_MAX_BYTES = 64 * 2**20
YAML_MAX_NODES = 2_000_000
YAML_MAX_DEPTH = 200


class LimitsConfig(BaseModel):
    """The ``limits`` section: bounds on input and on the work it asks for."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False)

    query_seconds: float = Field(60.0, gt=0, description="wall time of one `rocs query` (grounding and solving), seconds")
    query_memory_mb: int = Field(2048, ge=64, description="address space of the process that grounds and solves a query, MiB")
    max_repetition: int = Field(1000, ge=1, description="largest repetition number an import accepts")
    max_instance_number: int = Field(100_000, ge=1, description="largest instance number (the N of <class>_N) an import accepts")
    max_k: int = Field(64, ge=1, description="largest number of qualities per property (knowledge.k, --k)")
    max_restarts: int = Field(1000, ge=1, description="largest knowledge.n_init (k-means restarts)")
    file_max_mb: int = Field(256, ge=1, description="largest dataset CSV or query program, MiB")
    line_max_chars: int = Field(65_536, ge=80, description="longest line of a dataset CSV, characters")
    max_mass_kg: float = Field(100.0, gt=0, description="heaviest object an import or an extraction accepts, kilograms")
    max_extent_m: float = Field(5.0, gt=0, description="largest object extent an extraction accepts, metres (bounds the absolute extensions: extent, cavity depth, top area, capacity)")
    range_tolerance: float = Field(
        0.25, ge=0, le=1,
        description="how far a normalised property may lie outside [0, 1] (the published data has hollowness -0.15 and rigidity 1.13 from sensor noise)",
    )


DEFAULT_LIMITS = LimitsConfig()
