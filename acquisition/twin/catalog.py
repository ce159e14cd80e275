"""The object catalog of the twin: classes, instances and their physical parameters.

A catalog is YAML (``config/catalog/household.yaml``), validated here into typed values;
errors name the file and the key. Geometry is in metres in the object's own frame: origin
at the centre of its footprint on the table, x along the side camera's view direction
(length), y across it (width), z up (height).
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from pydantic import Field, model_validator

from rocs.config import _Strict, load_yaml, validate
from rocs.core.errors import RocsError
from rocs.core.names import check_class_name, check_number, shorten

Shape = Literal["box", "ball", "round_vessel", "rect_vessel"]


class InstanceSpec(_Strict):
    """One physical object.

    Attributes:
        name: ``<class>_<number>``.
        size: outer (length, width, height) in metres; a ball's three are its diameter, a
            round vessel's length is its rim diameter and its width includes the handle.
        mass: kilograms.
        friction: static Coulomb friction coefficient against the ramp and the table.
        kinetic_ratio: kinetic / static friction; once an object slips it slides with the
            lower coefficient (Bullet has one coefficient, the twin switches it).
        rolling_friction: rolling resistance length, metres (a ball starts rolling on a slope
            a when tan(a) > rolling_friction / radius).
        stiffness: contact stiffness of the object's top under the press, N/m; deformation
            under a force F is F / stiffness.
        wall: wall thickness of a vessel, metres.
        floor: height of a vessel's inner floor above the table, metres.
        bottom_ratio: footprint radius / rim radius of a round vessel (1 for a cylinder).
        handle: whether a round vessel has a handle (on its +y side).
    """

    name: str
    size: tuple[float, float, float]
    mass: float = Field(gt=0)
    friction: float = Field(gt=0)
    kinetic_ratio: float = Field(0.65, gt=0, le=1)
    rolling_friction: float = Field(0.0, ge=0)
    stiffness: float = Field(gt=0)
    wall: float = Field(0.0, ge=0)
    floor: float = Field(0.0, ge=0)
    bottom_ratio: float = Field(1.0, gt=0, le=1)
    handle: bool = False

    @model_validator(mode="after")
    def _positive_size(self):
        if min(self.size) <= 0:
            raise ValueError(f"size must be positive in every dimension, got {list(self.size)}")
        return self


class ClassSpec(_Strict):
    """A class of objects sharing a shape and a colour."""

    shape: Shape
    color: tuple[float, float, float] = (0.6, 0.6, 0.6)
    instances: list[InstanceSpec]


class Catalog(_Strict):
    """The whole catalog file."""

    description: str = ""
    classes: dict[str, ClassSpec]

    @model_validator(mode="after")
    def _consistent(self):
        for cls, spec in self.classes.items():
            try:
                check_class_name(cls, "class")
            except RocsError as exc:
                raise ValueError(str(exc)) from None
            for inst in spec.instances:
                if not inst.name.startswith(cls + "_") or not inst.name[len(cls) + 1 :].isdigit():
                    raise ValueError(f"instance {shorten(inst.name)} of class {cls!r} must be named {cls}_<number>")
                try:
                    check_number(inst.name[len(cls) + 1 :], "instance number", inst.name, 10**9)
                except RocsError as exc:
                    raise ValueError(str(exc)) from None
                if spec.shape in ("round_vessel", "rect_vessel"):
                    if inst.wall <= 0 or inst.floor <= 0:
                        raise ValueError(f"{inst.name}: a vessel needs wall > 0 and floor > 0")
                    if inst.floor >= inst.size[2]:
                        raise ValueError(f"{inst.name}: floor {inst.floor} m is not below the height {inst.size[2]} m")
        return self

    def instance(self, name: str) -> tuple[str, ClassSpec, InstanceSpec]:
        """``(class name, class spec, instance spec)`` of an instance name."""
        for cls, spec in self.classes.items():
            for inst in spec.instances:
                if inst.name == name:
                    return cls, spec, inst
        raise RocsError(f"instance {name!r} is not in the catalog")

    def select(self, classes: list[str] | None = None, instances: int | None = None) -> list[tuple[str, str]]:
        """``(instance, class)`` pairs of the chosen classes, the first ``instances`` of each.

        Raises:
            RocsError: for a class the catalog does not have.
        """
        chosen = classes or list(self.classes)
        out = []
        for cls in chosen:
            if cls not in self.classes:
                raise RocsError(f"class {cls!r} is not in the catalog; it has {', '.join(sorted(self.classes))}")
            members = sorted(self.classes[cls].instances, key=lambda i: int(i.name.rsplit("_", 1)[1]))
            if instances is not None and instances > len(members):
                raise RocsError(f"class {cls!r} has {len(members)} instance(s) in the catalog; {instances} were asked for (--instances)")
            out += [(i.name, cls) for i in members[: instances or len(members)]]
        return out


def load_catalog(path: Path | str) -> Catalog:
    """Load and validate a catalog YAML file."""
    path = Path(path)
    return validate(Catalog, load_yaml(path), path)
