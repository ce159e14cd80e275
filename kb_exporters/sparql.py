"""SPARQL queries over an RDF export: the examples the README shows, run by the tests.

They use only the fixed vocabulary (:mod:`kb_exporters.vocabulary`) and ``rdfs:label``,
never the data IRIs, so they work on an export with any base IRI. Change the value in
``VALUES`` to ask about another quality or instance.
"""

from __future__ import annotations

from kb_exporters.soma import SOMA
from kb_exporters.vocabulary import DUL, VOCABULARY_IRI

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


# The same question in SOMA's and DUL's terms only, over an export aligned with SOMA
# (--align soma): the classes in which at least half of the objects have a SOMA:Containment
# disposition in the region labelled containment_3. SOMA has no class-level proportion, so
# it is counted from the objects; an object counts for its most specific class under
# dul:PhysicalObject.
SOMA_CLASSES_WITH_DISPOSITION = f"""\
PREFIX rdfs: <http://www.w3.org/2000/01/rdf-schema#>
PREFIX dul: <{DUL}>
PREFIX soma: <{SOMA}>
""" + """\
SELECT ?class ?proportion WHERE {
  {
    SELECT ?type (COUNT(DISTINCT ?object) AS ?members) (COUNT(DISTINCT ?holder) AS ?holders) WHERE {
      ?object a ?type .
      ?type rdfs:subClassOf+ dul:PhysicalObject .
      FILTER NOT EXISTS { ?object a ?narrower . ?narrower rdfs:subClassOf+ ?type . }
      OPTIONAL {
        VALUES ?regionLabel { "containment_3" }
        ?object soma:hasDisposition ?disposition .
        ?disposition a soma:Containment ;
            dul:hasRegion ?region .
        ?region rdfs:label ?regionLabel .
        BIND (?object AS ?holder)
      }
    }
    GROUP BY ?type
  }
  ?type rdfs:label ?class .
  BIND (?holders / ?members AS ?proportion)
  FILTER (?proportion >= 0.5)
}
ORDER BY DESC(?proportion) ?class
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
