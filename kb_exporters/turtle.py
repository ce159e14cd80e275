"""Deterministic Turtle and N-Triples writers over any iterable of rdflib triples.

rdflib's own Turtle serializer recomputes a prefixed name for every term of every triple
(a 10^5-instance knowledge base took minutes) and writes an ``xsd:double`` with 7
significant digits. These writers group triples by subject, sort everything (the same
triples give the same bytes whatever order they come in, in any process), format each
distinct term once, and write a double typed with its exact lexical form. Literal escaping
is rdflib's, so what they write is what rdflib would write, term for term.
"""

from __future__ import annotations

import re
from collections import defaultdict
from collections.abc import Iterable, Mapping

from rdflib import OWL, RDF, XSD, BNode, Literal, URIRef
from rdflib.plugins.serializers.nt import _nt_row

# A conservative PN_LOCAL (Turtle 1.1): ASCII name characters and %XX escapes, not ending
# in a dot. Anything else is written as a full <IRI>, which is always valid.
_PN_LOCAL = re.compile(r"(?:[A-Za-z0-9_]|%[0-9A-Fa-f]{2})(?:(?:[A-Za-z0-9_.\-]|%[0-9A-Fa-f]{2})*(?:[A-Za-z0-9_\-]|%[0-9A-Fa-f]{2}))?")
_DECLARED = {OWL.Class, OWL.ObjectProperty, OWL.DatatypeProperty, OWL.AnnotationProperty}
_PN_PREFIX = re.compile(r"[A-Za-z](?:[A-Za-z0-9_.\-]*[A-Za-z0-9_\-])?")


class _Terms:
    """Turtle text of terms, each computed once."""

    def __init__(self, prefixes: Mapping[str, str]):
        # longest namespace first, so that inst: wins over a base namespace containing it;
        # a prefix Turtle cannot spell (rdflib binds "" in some graphs) is not used
        self.prefixes = sorted(((str(ns), p) for p, ns in prefixes.items() if _PN_PREFIX.fullmatch(p)), key=lambda x: (-len(x[0]), x[1]))
        self.used: set[str] = set()
        self.cache: dict = {}

    def __call__(self, term) -> str:
        text = self.cache.get(term)
        if text is None:
            text = self.cache[term] = self._format(term)
        return text

    def _iri(self, iri: str) -> str:
        for ns, prefix in self.prefixes:
            if iri.startswith(ns) and _PN_LOCAL.fullmatch(iri[len(ns) :]):
                self.used.add(prefix)
                return f"{prefix}:{iri[len(ns):]}"
        return f"<{iri}>"

    def _format(self, term) -> str:
        if isinstance(term, URIRef):
            return self._iri(str(term))
        if isinstance(term, BNode):
            return term.n3()
        if isinstance(term, Literal):
            if term.datatype == XSD.double:
                # typed: the short form would be rdflib's lossy %e
                return term._literal_n3(use_plain=False, qname_callback=self._iri)
            return term._literal_n3(use_plain=True, qname_callback=self._iri)
        raise TypeError(f"not an RDF term: {term!r}")


def turtle(triples: Iterable[tuple], prefixes: Mapping[str, str]) -> tuple[bytes, int]:
    """Turtle of the distinct ``triples``, and their number.

    Args:
        triples: rdflib ``(subject, predicate, object)`` triples, duplicates allowed.
        prefixes: ``{prefix: namespace}``; only those used are declared.
    """
    by_subject: dict = defaultdict(lambda: defaultdict(set))
    for s, p, o in triples:
        by_subject[s][p].add(o)
    fmt = _Terms(prefixes)
    blocks: list[str] = []
    count = 0

    def rank(subject) -> int:
        # the ontology header first, then classes and properties, individuals, and blank
        # nodes last: the order a reader of the file wants
        types = by_subject[subject].get(RDF.type, ())
        if OWL.Ontology in types:
            return 0
        if isinstance(subject, BNode):
            return 3
        return 1 if any(t in _DECLARED for t in types) else 2

    for s in sorted(by_subject, key=lambda t: (rank(t), fmt(t))):
        # rdf:type first, as "a", then the predicates in text order
        predicates = sorted(by_subject[s], key=lambda p: (p != RDF.type, fmt(p)))
        parts = []
        for p in predicates:
            objects = sorted(fmt(o) for o in by_subject[s][p])
            count += len(objects)
            verb = "a" if p == RDF.type else fmt(p)
            parts.append(f"{verb} " + ",\n        ".join(objects))
        blocks.append(f"{fmt(s)} " + " ;\n    ".join(parts) + " .\n")
    head = "".join(f"@prefix {p}: <{ns}> .\n" for ns, p in sorted(fmt.prefixes, key=lambda x: x[1]) if p in fmt.used)
    return (head + "\n" + "\n".join(blocks)).encode("utf-8"), count


def ntriples(triples: Iterable[tuple]) -> tuple[bytes, int]:
    """N-Triples of the distinct ``triples``, lines sorted, and their number."""
    lines = sorted({_nt_row(t) for t in triples})
    return "".join(lines).encode("utf-8"), len(lines)
