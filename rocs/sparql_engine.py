"""Read-only SPARQL 1.1 over the knowledge base's RDF, with an embedded Oxigraph store.

The graph is the one ``rocs export ttl`` writes (:func:`kb_exporters.owl.triples`), loaded
into an in-memory ``pyoxigraph.Store``. Oxigraph rather than rdflib's engine: on a
10^5-instance KB the README's queries take milliseconds there and seconds in rdflib
(``benchmarks/bench_sparql.py``).

Only queries run: an update (INSERT, DELETE, LOAD, ...) is refused, and so is ``SERVICE``,
which would make the server call other hosts. Results are SPARQL 1.1 Query Results JSON
or CSV; a result larger than the caller's row bound is refused, not cut.
"""

from __future__ import annotations

import csv
import io
import re
from dataclasses import dataclass

from kb_exporters.owl import triples
from kb_exporters.turtle import ntriples
from rocs.core.errors import RocsError
from rocs.knowledge import KnowledgeBase

JSON_RESULTS = "application/sparql-results+json"
CSV_RESULTS = "text/csv"
NTRIPLES = "application/n-triples"

# Strings, IRIs and comments are skipped before keywords are looked for, so that a label
# "service" or an IRI <.../delete> is not taken for one; variables (?x, $x) and prefixed
# names (rocs:service) are matched whole for the same reason.
_TOKEN = re.compile(
    r'"""(?:[^"\\]|\\.|"(?!""))*"""'
    r"|'''(?:[^'\\]|\\.|'(?!''))*'''"
    r'|"(?:[^"\\\n]|\\.)*"'
    r"|'(?:[^'\\\n]|\\.)*'"
    r"|<[^<>\"{}|^`\\\s]*>"
    r"|#[^\n]*"
    r"|[?$][A-Za-z0-9_\u00b7-\uffff]+"
    r"|[A-Za-z0-9_\u00b7-\uffff.\-]*:[A-Za-z0-9_\u00b7-\uffff.\-%:]*"
    r"|(?P<word>[A-Za-z]+)",
    re.DOTALL,
)
_UPDATE = {"INSERT", "DELETE", "LOAD", "CLEAR", "DROP", "CREATE", "ADD", "MOVE", "COPY", "WITH"}


def check_read_only(query: str) -> None:
    """Refuse an update or a ``SERVICE`` call.

    Raises:
        RocsError: naming the keyword found.
    """
    for match in _TOKEN.finditer(query):
        word = (match.group("word") or "").upper()
        if word == "SERVICE":
            raise RocsError("sparql: SERVICE is not allowed (the endpoint does not call other hosts)")
        if word in _UPDATE:
            raise RocsError(f"sparql: {word} is an update; this endpoint is read-only and answers queries only")


@dataclass(frozen=True)
class SparqlResult:
    """The answer to a SPARQL query.

    Attributes:
        kind: ``"select"``, ``"ask"`` or ``"graph"`` (CONSTRUCT and DESCRIBE).
        variables: the SELECT variables, in order (empty otherwise).
        bindings: per row ``{variable: term}``, each term as in SPARQL JSON results
            (``{"type": "uri" | "literal" | "bnode", "value": ..., "datatype"?, "xml:lang"?}``);
            unbound variables are absent.
        boolean: the ASK answer (``None`` otherwise).
        triples: N-Triples lines of a CONSTRUCT or DESCRIBE result.
    """

    kind: str
    variables: tuple[str, ...] = ()
    bindings: tuple[dict, ...] = ()
    boolean: bool | None = None
    triples: tuple[str, ...] = ()

    def to_json(self) -> dict:
        """SPARQL 1.1 Query Results JSON (a graph result as ``{"triples": [...]}``)."""
        if self.kind == "ask":
            return {"head": {}, "boolean": self.boolean}
        if self.kind == "graph":
            return {"triples": list(self.triples)}
        return {"head": {"vars": list(self.variables)}, "results": {"bindings": [dict(b) for b in self.bindings]}}

    def to_csv(self) -> str:
        """SPARQL 1.1 Query Results CSV: values without their types, CRLF line ends."""
        out = io.StringIO()
        writer = csv.writer(out, lineterminator="\r\n")
        if self.kind == "ask":
            writer.writerow(["boolean"])
            writer.writerow(["true" if self.boolean else "false"])
        elif self.kind == "graph":
            raise RocsError("sparql: a CONSTRUCT or DESCRIBE result is a graph; ask for application/n-triples, not CSV")
        else:
            writer.writerow(self.variables)
            for row in self.bindings:
                writer.writerow([_csv_value(row[v]) if v in row else "" for v in self.variables])
        return out.getvalue()

    def to_ntriples(self) -> str:
        return "".join(self.triples)


def _csv_value(term: dict) -> str:
    return f"_:{term['value']}" if term["type"] == "bnode" else term["value"]


def _term_json(term) -> dict:
    import pyoxigraph as ox

    if isinstance(term, ox.NamedNode):
        return {"type": "uri", "value": term.value}
    if isinstance(term, ox.BlankNode):
        return {"type": "bnode", "value": term.value}
    if isinstance(term, ox.Literal):
        out = {"type": "literal", "value": term.value}
        if term.language:
            out["xml:lang"] = term.language
        elif term.datatype.value != "http://www.w3.org/2001/XMLSchema#string":
            out["datatype"] = term.datatype.value
        return out
    # RDF-star quoted triples have no SPARQL 1.1 JSON form
    return {"type": "literal", "value": str(term)}


class SparqlEngine:
    """The KB's RDF graph in an in-memory Oxigraph store.

    Args:
        kb: the knowledge base.
        base_iri: the IRI its data is minted under (the config's ``export.base_iri``).
    """

    def __init__(self, kb: KnowledgeBase, base_iri: str):
        import pyoxigraph as ox

        data, self.triple_count = ntriples(triples(kb, base_iri, instances=True))
        self._store = ox.Store()
        self._store.bulk_load(data, format=ox.RdfFormat.N_TRIPLES)

    def query(self, query: str, *, max_rows: int = 10_000) -> SparqlResult:
        """Run a read-only query.

        Args:
            query: SPARQL 1.1 query text.
            max_rows: the most result rows (or triples) answered; a larger result is an
                error asking for a LIMIT.

        Raises:
            RocsError: an update, SERVICE, a syntax error (with Oxigraph's position), a
                result over ``max_rows``.
        """
        import pyoxigraph as ox

        check_read_only(query)
        try:
            result = self._store.query(query)
        except SyntaxError as exc:
            raise RocsError(f"sparql: not a valid SPARQL 1.1 query: {exc}") from None
        except OSError as exc:
            raise RocsError(f"sparql: the query failed: {exc}") from None
        if isinstance(result, ox.QueryBoolean):
            return SparqlResult("ask", boolean=bool(result))
        too_many = RocsError(f"sparql: the result has more than {max_rows} rows; add a LIMIT (or narrow the query)")
        if isinstance(result, ox.QuerySolutions):
            variables = tuple(v.value for v in result.variables)
            rows = []
            for solution in result:
                if len(rows) == max_rows:
                    raise too_many
                row = {}
                for v in variables:
                    term = solution[v]
                    if term is not None:
                        row[v] = _term_json(term)
                rows.append(row)
            return SparqlResult("select", variables=variables, bindings=tuple(rows))
        lines = []
        for triple in result:
            if len(lines) == max_rows:
                raise too_many
            lines.append(f"{triple} .\n")
        return SparqlResult("graph", triples=tuple(lines))
