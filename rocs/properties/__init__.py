"""Properties: one module per physical property (a pure ``extract`` function each) and
the definitions of the ten properties and their composition; :mod:`rocs.properties.absolute`
holds the absolute-scale RoCS extensions."""

from rocs.core.definitions import ABSOLUTE, ALL, FUNCTIONAL, KNOWLEDGE, MEASURED, PHYSICAL, PropertyDef, compose

__all__ = ["ABSOLUTE", "ALL", "FUNCTIONAL", "KNOWLEDGE", "MEASURED", "PHYSICAL", "PropertyDef", "compose"]
