"""The ten RoCS properties: their names, dimensions and how functional ones compose.

This is the one place that knows the property hierarchy of the paper (section 2): six
physical properties measured by experiments, four functional ones composed from them.
Dimension names follow the published RoCS dataset's CSV headers so that files round-trip.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class PropertyDef:
    """A property and the dimensions of its value vector.

    Attributes:
        name: property name, a lower-case identifier (``"size"``).
        dimensions: names of the value's components, in order (``("length", "width",
            "height")``); a scalar property has one dimension.
        kind: ``"physical"`` (measured) or ``"functional"`` (composed).
        experiment: for a physical property, the experiment that measures it.
        composition: for a functional property, ``(property, dimension, sign)`` triples
            giving each component from a physical value.
    """

    name: str
    dimensions: tuple[str, ...]
    kind: str
    experiment: str | None = None
    composition: tuple[tuple[str, str, int], ...] = ()

    @property
    def is_physical(self) -> bool:
        return self.kind == "physical"


SIZE_DIMS = ("length", "width", "height")

PHYSICAL: dict[str, PropertyDef] = {
    p.name: p
    for p in (
        PropertyDef("size", SIZE_DIMS, "physical", experiment="visual"),
        PropertyDef("flatness", ("flatness",), "physical", experiment="visual"),
        PropertyDef("hollowness", ("hollowness",), "physical", experiment="visual"),
        # The published data calls heaviness "weight" and stores kilograms.
        PropertyDef("heaviness", ("weight",), "physical", experiment="weight"),
        PropertyDef("rigidity", ("rigidity",), "physical", experiment="rigidity"),
        PropertyDef("roughness", ("roughness",), "physical", experiment="roughness"),
    )
}


def _from(prop: str, *dims: str, sign: int = 1) -> tuple[tuple[str, str, int], ...]:
    return tuple((prop, d, sign) for d in dims)


FUNCTIONAL: dict[str, PropertyDef] = {
    p.name: p
    for p in (
        # co = [si, ho]
        PropertyDef(
            "containment",
            (*SIZE_DIMS, "hollowness"),
            "functional",
            composition=_from("size", *SIZE_DIMS) + _from("hollowness", "hollowness"),
        ),
        # su = [si, fl, ri]; component order as in the published support.csv
        PropertyDef(
            "support",
            ("flatness", "rigidity", *SIZE_DIMS),
            "functional",
            composition=_from("flatness", "flatness")
            + _from("rigidity", "rigidity")
            + _from("size", *SIZE_DIMS),
        ),
        # mo = [he, ro]
        PropertyDef(
            "movability",
            ("weight", "roughness"),
            "functional",
            composition=_from("heaviness", "weight") + _from("roughness", "roughness"),
        ),
        # bl = -mo
        PropertyDef(
            "blockage",
            ("inv_weight", "inv_roughness"),
            "functional",
            composition=_from("heaviness", "weight", sign=-1)
            + _from("roughness", "roughness", sign=-1),
        ),
    )
}

ALL: dict[str, PropertyDef] = {**PHYSICAL, **FUNCTIONAL}

EXPERIMENTS: tuple[str, ...] = ("visual", "rigidity", "roughness", "weight")


def physical_of_experiment(experiment: str) -> list[PropertyDef]:
    """The physical properties one experiment measures."""
    return [p for p in PHYSICAL.values() if p.experiment == experiment]


def compose(functional: PropertyDef, physical_values: dict[str, dict[str, float]]) -> list[float] | None:
    """Compose a functional property's value vector from physical values.

    Args:
        functional: the functional property.
        physical_values: ``{property: {dimension: value}}``.

    Returns:
        The component values in ``functional.dimensions`` order, or ``None`` when a
        needed physical value is missing (a failed measurement composes to nothing).
    """
    out: list[float] = []
    for prop, dim, sign in functional.composition:
        value = physical_values.get(prop, {}).get(dim)
        if value is None:
            return None
        out.append(sign * value)
    return out
