"""Properties: one module per physical property (a pure ``extract`` function each) and
the definitions of the ten properties and their composition."""

from rocs.core.definitions import ALL, EXPERIMENTS, FUNCTIONAL, PHYSICAL, PropertyDef, compose

__all__ = ["ALL", "EXPERIMENTS", "FUNCTIONAL", "PHYSICAL", "PropertyDef", "compose"]
