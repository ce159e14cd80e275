"""SPARQL queries over an RDF export: the examples the README shows, run by the tests.

They use only the fixed vocabulary (:mod:`kb_exporters.vocabulary`) and ``rdfs:label``,
never the data IRIs, so they work on an export with any base IRI. Change the value in
``VALUES`` to ask about another quality or instance.
"""

from __future__ import annotations

from kb_exporters.vocabulary import VOCABULARY_IRI

PREFIXES = f"""\
PREFIX rdfs: <http://www.w3.org/2000/01/rdf-schema#>
PREFIX rocs: <{VOCABULARY_IRI}>
"""

# The classes whose instances mostly hold a quality: membership proportion >= 0.5.
CLASSES_WITH_QUALITY = PREFIXES + """\
SELECT ?class ?proportion WHERE {
  VALUES ?qualityLabel { "containment_3" }
  ?quality a rocs:Quality ;
      rdfs:label ?qualityLabel .
  ?membership a rocs:Membership ;
      rocs:quality ?quality ;
      rocs:concept ?concept ;
      rocs:proportion ?proportion .
  ?concept rdfs:label ?class .
  FILTER (?proportion >= 0.5)
}
ORDER BY DESC(?proportion) ?class
"""

# The qualities one instance holds, with their properties.
INSTANCE_QUALITIES = PREFIXES + """\
SELECT ?property ?quality WHERE {
  VALUES ?instanceLabel { "cup_1" }
  ?instance rdfs:label ?instanceLabel ;
      a ?class ;
      rocs:hasQuality ?q .
  ?class rdfs:subClassOf rocs:HouseholdObject .
  ?q rdfs:label ?quality ;
      rocs:ofProperty ?p .
  ?p rdfs:label ?property .
}
ORDER BY ?property
"""


def with_value(query: str, variable: str, value: str) -> str:
    """``query`` with the ``VALUES`` of ``?variable`` set to the string ``value``."""
    marker = f"VALUES ?{variable} {{ "
    start = query.index(marker) + len(marker)
    end = query.index(" }", start)
    return query[:start] + string_literal(value) + query[end:]


_ECHAR = {"\\": "\\\\", '"': '\\"', "\n": "\\n", "\r": "\\r", "\t": "\\t", "\b": "\\b", "\f": "\\f"}


def string_literal(text: str) -> str:
    """A SPARQL string literal for any text.

    The grammar requires escaping only ``"``, ``\\``, LF and CR, but rdflib's parser also
    loses a raw tab, so every character SPARQL has an escape for (ECHAR) is escaped.
    """
    return '"' + "".join(_ECHAR.get(c, c) for c in text) + '"'
