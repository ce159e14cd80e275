"""IRIs for the data of an export: any name becomes a valid IRI, and comes back from it.

A name is never pasted into an IRI. Every character that RFC 3987 does not allow
unescaped in a path segment of an IRI (``iunreserved``: ASCII letters, digits, ``-._~``
and the non-ASCII ``ucschar`` ranges) is percent-encoded as its UTF-8 bytes; ``%`` itself
is always encoded, so the encoding is injective and :func:`unescape` inverts it exactly.
Spaces, quotes, ``#``, ``/``, ``:-``, newlines and control characters are all encoded;
letters such as ``é`` or ``杯`` stay readable. Non-ASCII separators and format characters
(no-break space, U+2028, zero-width and bidi controls) are encoded too although RFC 3987
admits some of them: RFC 3987 forbids bidi controls in IRIs, and parsers such as rdflib's
N-Triples reader end an IRI at any Unicode space.

Every kind of thing has its own sub-namespace of the base IRI (``class/``,
``instance/``, ...), so a class and an instance that share a name get different IRIs.
Compound nodes (a membership is a class and a quality) join escaped names with ``/``,
which escaping never leaves inside a name.
"""

from __future__ import annotations

import re
import unicodedata
from urllib.parse import unquote

from rdflib import Namespace, URIRef

from rocs.core.errors import RocsError

_SCHEME = re.compile(r"^[A-Za-z][A-Za-z0-9+.\-]*:")
_UNRESERVED_ASCII = frozenset("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-._~")
# RFC 3987 gen-delims, sub-delims and "%": a base IRI may hold them, a name never does.
_IRI_DELIMITERS = frozenset(":/?#[]@!$&'()*+,;=%")


def _is_ucschar(code: int) -> bool:
    # RFC 3987 section 2.2, ucschar. The private-use planes 15 and 16 are iprivate, which
    # is allowed only in a query, so they are encoded here.
    if 0xA0 <= code <= 0xD7FF or 0xF900 <= code <= 0xFDCF or 0xFDF0 <= code <= 0xFFEF:
        return True
    return 0x10000 <= code <= 0xEFFFD and (code & 0xFFFF) <= 0xFFFD


def _iri_char(char: str) -> bool:
    # What escape() leaves unencoded in a name.
    return char in _UNRESERVED_ASCII or (_is_ucschar(ord(char)) and unicodedata.category(char)[0] not in "CZ")


def escape(name: str) -> str:
    """``name`` as an IRI path segment (percent-encoded where RFC 3987 requires).

    >>> escape("metal_box")
    'metal_box'
    >>> escape('Box "A"#1 :- x')
    'Box%20%22A%22%231%20%3A-%20x'
    >>> escape("tasse_à_café")
    'tasse_à_café'

    Raises:
        RocsError: for an empty name (it would denote the namespace itself) or one that is
            not Unicode text (a lone surrogate has no UTF-8 form).
    """
    if not name:
        raise RocsError("an empty name cannot be exported: it would denote the namespace itself")
    out: list[str] = []
    for char in name:
        code = ord(char)
        if _iri_char(char):
            out.append(char)
            continue
        try:
            raw = char.encode("utf-8")
        except UnicodeEncodeError:
            raise RocsError(f"name {name!r} is not valid Unicode text (lone surrogate U+{code:04X})") from None
        out.extend(f"%{byte:02X}" for byte in raw)
    return "".join(out)


def unescape(segment: str) -> str:
    """The name an :func:`escape` d segment stands for."""
    return unquote(segment, encoding="utf-8", errors="strict")


class DataNamespace:
    """IRIs of one export's data under a base IRI ending in ``#`` or ``/``.

    Attributes:
        base: the base IRI.
        ontology: the ontology's IRI, the base without its final ``#`` or ``/``.
    """

    KINDS = ("class", "instance", "property", "quality", "membership", "measurement", "centroid", "trait")

    def __init__(self, base: str):
        if not base.endswith(("#", "/")) or not _SCHEME.match(base):
            raise RocsError(f"base IRI {base!r} must be an absolute IRI ending in '#' or '/' so that names can be appended")
        bad = [c for c in base if not (_iri_char(c) or c in _IRI_DELIMITERS)]
        if bad:
            raise RocsError(f"base IRI {base!r} contains characters an IRI cannot hold: {''.join(sorted(set(bad)))!r}")
        self.base = base
        self.ontology = URIRef(base[:-1])
        self.namespaces = {kind: Namespace(f"{base}{kind}/") for kind in self.KINDS}

    def prefixes(self) -> dict[str, Namespace]:
        """Short Turtle/SPARQL prefixes of the sub-namespaces, e.g. ``inst:cup_1``.

        Not ``trait``: only aligned exports mint traits (:mod:`kb_exporters.soma`), and a
        plain export binds the same prefixes as before they existed.
        """
        short = {"class": "cls", "instance": "inst", "property": "prop", "quality": "qual", "membership": "mem", "measurement": "meas", "centroid": "ctr"}
        return {prefix: self.namespaces[kind] for kind, prefix in short.items()}

    def _iri(self, kind: str, *names: str) -> URIRef:
        return URIRef(self.namespaces[kind] + "/".join(escape(str(n)) for n in names))

    def object_class(self, name: str) -> URIRef:
        return self._iri("class", name)

    def instance(self, name: str) -> URIRef:
        return self._iri("instance", name)

    def property(self, name: str) -> URIRef:
        return self._iri("property", name)

    def quality(self, label: str) -> URIRef:
        return self._iri("quality", label)

    def membership(self, class_name: str, label: str) -> URIRef:
        return self._iri("membership", class_name, label)

    def centroid(self, label: str, dimension: str) -> URIRef:
        return self._iri("centroid", label, dimension)

    def trait(self, instance: str, prop: str) -> URIRef:
        """The quality (in DUL's sense: of this one object) an instance has of a property."""
        return self._iri("trait", instance, prop)

    def measurement(self, instance: str, repetition: int, experiment: str, prop: str, dimension: str) -> URIRef:
        return self._iri("measurement", instance, str(repetition), experiment, prop, dimension)

    def name_of(self, iri: str, kind: str) -> str:
        """The name an IRI of ``kind`` was minted from (the inverse of the minting).

        Raises:
            RocsError: when ``iri`` is not in that sub-namespace.
        """
        ns = str(self.namespaces[kind])
        if not iri.startswith(ns):
            raise RocsError(f"{iri} is not a {kind} IRI of {self.base}")
        return unescape(iri[len(ns) :])
