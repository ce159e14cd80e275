"""ASP facts for clingo: the knowledge base as ground atoms that ``reasoning/`` reads.

Fact schema (every program in ``reasoning/`` relies on exactly this):

==========================  ===========================================================
``class(C)``                C is an object class
``instance(I)``             I is an observed object instance
``instance_of(I, C)``       instance I belongs to class C
``property(P)``             P is one of the ten properties or an absolute extension
``physical(P)``             P is a physical property (size, flatness, ...)
``functional(P)``           P is a functional property (containment, support, ...)
``absolute(P)``             P is an absolute-scale RoCS extension (extent, top_area,
                            cavity_depth, capacity; not one of the paper's ten)
``quality(Q, P)``           Q is a quality of property P
``quality_index(Q, N)``     Q is the N-th quality of its property (0 = lowest centroid)
``holds(I, Q)``             instance I has quality Q
``membership(C, Q, M)``     M per mille of class C's instances hold Q (integer 0..1000;
                            clingo has no floats); absent means 0
``class_size(C, N)``        class C has N instances
``measured(I, P, D, R, V)`` (with ``--measurements``) repetition R of instance I measured
                            dimension D of P as V micro-units (an integer, value x 10^6)
``provenance(K, V)``        run id, config hash, tool version, seeds (and, for a transferred KB, whose terms and who measured), as strings
==========================  ===========================================================

Names are never pasted: a name that is a safe clingo constant (lower-case start, letters,
digits, underscores) is written as is; any other name is a quoted string with ``\\``,
``"`` and newlines escaped, so no name can end a fact or add a rule.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

from kb_exporters.base import ExportOptions, ExportSource
from rocs.core.errors import RocsError
from rocs.knowledge import KnowledgeBase
from rocs.properties import KNOWLEDGE

_CONSTANT = re.compile(r"^_*[a-z][A-Za-z0-9_]*$")
# Words clingo reserves; a class called "not" must be quoted.
_RESERVED = {"not", "inf", "sup", "infimum", "supremum"}
# clingo integers are 32-bit and overflow silently; the adequacy test of reasoning/ersatz.lp
# multiplies a score by up to 1000.
_CLINGO_INT_MAX = 2**31 - 1


def term(name: str) -> str:
    """A clingo term that denotes ``name`` and nothing else.

    >>> term("metal_box")
    'metal_box'
    >>> term('Box "A". evil :- x.')
    '"Box \\\\"A\\\\". evil :- x."'
    """
    # fullmatch: with match, "$" also matches before a final newline, and "abc\n" would be
    # pasted as the constant abc.
    if _CONSTANT.fullmatch(name) and name not in _RESERVED:
        return name
    return string(name)


def string(text: str) -> str:
    """A clingo string literal for any text (provenance values stay strings even when
    they happen to look like constants).

    Raises:
        RocsError: for text holding a NUL character, which clingo's lexer ends a program
            at and has no escape for.
    """
    if "\x00" in text:
        raise RocsError(f"{text!r}: a name with a NUL character cannot be written as a clingo term")
    escaped = text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
    return f'"{escaped}"'


def symbol_name(symbol) -> str:
    """The Python name back from a clingo symbol made by :func:`term`."""
    import clingo

    if symbol.type == clingo.SymbolType.String:
        return symbol.string
    return str(symbol)


def per_mille(proportion: float) -> int:
    """A membership proportion as the integer per mille clingo can compare."""
    return int(round(proportion * 1000))


def facts(kb: KnowledgeBase, options: ExportOptions = ExportOptions(), measurements: list[dict] | None = None) -> str:
    """The knowledge base as ASP facts, one per line, in a stable order."""
    lines: list[str] = ["% RoCS knowledge base facts; schema in kb_exporters/asp.py"]
    for key, value in sorted(_flat_provenance(kb.provenance).items()):
        lines.append(f"provenance({term(key)},{string(value)}).")
    properties = kb.properties  # recomputed from every quality on each access
    for prop in properties:
        lines.append(f"property({prop}).")
        lines.append(f"{KNOWLEDGE[prop].kind}({prop}).")
    for prop in properties:
        for q in kb.qualities_of(prop):
            lines.append(f"quality({term(q.label)},{prop}).")
            lines.append(f"quality_index({term(q.label)},{q.index}).")
    for cls in sorted(kb.memberships):
        c = term(cls)
        lines.append(f"class({c}).")
        size = max((m.class_size for m in kb.memberships[cls].values()), default=0)
        lines.append(f"class_size({c},{size}).")
        for label, m in sorted(kb.memberships[cls].items()):
            lines.append(f"membership({c},{term(label)},{per_mille(m.proportion)}).")
    if options.with_instances:
        for instance in sorted(kb.holds):
            i = term(instance)
            lines.append(f"instance({i}).")
            lines.append(f"instance_of({i},{term(kb.instances[instance])}).")
            for prop in properties:
                label = kb.holds[instance].get(prop)
                if label is not None:
                    lines.append(f"holds({i},{term(label)}).")
    if measurements:
        for row in measurements:
            value = row.value
            if value is None:
                continue
            micro = int(round(value * 1_000_000)) if math.isfinite(value) else None
            if micro is None or not -_CLINGO_INT_MAX - 1 <= micro <= _CLINGO_INT_MAX:
                raise RocsError(
                    f"measurement of {row.instance!r}, {row.property!r} {row.dimension!r} (repetition {row.repetition}): "
                    f"value {value!r} does not fit clingo's 32-bit integers as micro-units (value x 10^6)"
                )
            lines.append(f"measured({term(row.instance)},{term(row.property)},{term(row.dimension)},{row.repetition},{micro}).")
    return "\n".join(lines) + "\n"


def _flat_provenance(provenance: dict) -> dict[str, str]:
    out = {}
    for key in ("run_id", "config_hash", "rocs_version"):
        if key in provenance:
            out[key] = str(provenance[key])
    for key, value in sorted(provenance.get("seeds", {}).items()):
        out[f"seed_{key}"] = str(value)
    # A transferred KB says whose terms its qualities are in and which robot measured.
    for role in ("terms", "measured_by"):
        for key, value in sorted(provenance.get(role, {}).items()):
            out[f"{role}_{key}"] = str(value)
    return out


class AspExporter:
    name = "asp"
    description = "ASP facts for clingo (class/1, instance/1, holds/2, membership/3 in per mille, ...)"

    def export(self, source: ExportSource, out: Path, options: ExportOptions) -> dict:
        measurements = source.store.measurements() if options.measurements and options.with_instances else None
        text = facts(source.kb, options, measurements)
        out = Path(out)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(text, encoding="utf-8")
        return {"file": str(out), "facts": text.count("\n") - 1}
