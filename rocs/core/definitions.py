"""The ten RoCS properties: their names, dimensions and how functional ones compose.

This is the one place that knows the property hierarchy of the paper (section 2): six
physical properties measured by experiments, four functional ones composed from them.
Dimension names follow the published RoCS dataset's CSV headers so that files round-trip.

Beside the ten, :data:`ABSOLUTE` holds the RoCS extensions: measurements in absolute units
(metres, square metres, millilitres) from the same observations. The ten are scale-free by
design (size is normalised by the largest extent, hollowness is depth over height), so
nothing in them says that a plate holds almost no soup; these do. They never replace or
change the ten: :data:`ALL` stays the paper's ten, and a store without absolute
measurements (the published dataset has none) gives exactly the paper's knowledge.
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
    unit: str = ""

    @property
    def is_physical(self) -> bool:
        return self.kind == "physical"

    @property
    def is_absolute(self) -> bool:
        """A RoCS extension measured in absolute units, not one of the paper's ten."""
        return self.kind == "absolute"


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

# RoCS extensions (not in the paper): absolute-scale measurements of the visual experiment.
# Mass needs no extension: heaviness is already kilograms (the published data's unit).
ABSOLUTE: dict[str, PropertyDef] = {
    p.name: p
    for p in (
        # the side camera's box before size normalises it; length is the front only (one view)
        PropertyDef("extent", SIZE_DIMS, "absolute", experiment="visual", unit="m"),
        # the outline of the object's top band seen from above (rocs.features.footprint)
        PropertyDef("top_area", ("top_area",), "absolute", experiment="visual", unit="m2"),
        # h - b of hollowness, in metres
        PropertyDef("cavity_depth", ("cavity_depth",), "absolute", experiment="visual", unit="m"),
        # the cavity's opening area times its mean depth below the rim
        PropertyDef("capacity", ("capacity",), "absolute", experiment="visual", unit="ml"),
    )
}

# Every property a value can be measured for, and every property knowledge is built for.
MEASURED: dict[str, PropertyDef] = {**PHYSICAL, **ABSOLUTE}
KNOWLEDGE: dict[str, PropertyDef] = {**ALL, **ABSOLUTE}


def register_physical(prop: PropertyDef) -> PropertyDef:
    """Add a physical property measured by an added experiment (:mod:`rocs.experiments`).

    It joins :data:`PHYSICAL`, :data:`ALL`, :data:`MEASURED` and :data:`KNOWLEDGE` in
    place, so every module that reads them (value checks, knowledge generation, exports)
    sees it; :func:`unregister_physical` takes it out again.

    Raises:
        ValueError: when the property is not physical, names no experiment, has no
            dimensions or takes a name already in use.
    """
    if not prop.is_physical or not prop.experiment:
        raise ValueError(f"property {prop.name!r}: only physical properties measured by an experiment can be added")
    if not prop.dimensions:
        raise ValueError(f"property {prop.name!r} has no dimensions")
    if prop.name in KNOWLEDGE:
        raise ValueError(f"a property {prop.name!r} is already defined")
    for table in (PHYSICAL, ALL, MEASURED, KNOWLEDGE):
        table[prop.name] = prop
    return prop


def unregister_physical(name: str) -> None:
    """Remove a property added by :func:`register_physical` (the paper's six stay)."""
    if name in _PAPER_PHYSICAL:
        raise ValueError(f"property {name!r} is one of the paper's and cannot be removed")
    for table in (PHYSICAL, ALL, MEASURED, KNOWLEDGE):
        table.pop(name, None)


_PAPER_PHYSICAL = frozenset(PHYSICAL)


def physical_of_experiment(experiment: str) -> list[PropertyDef]:
    """The physical properties one experiment measures."""
    return [p for p in PHYSICAL.values() if p.experiment == experiment]


def absolute_of_experiment(experiment: str) -> list[PropertyDef]:
    """The absolute-scale extensions one experiment measures."""
    return [p for p in ABSOLUTE.values() if p.experiment == experiment]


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
