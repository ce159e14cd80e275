"""Reading YAML strictly: safe tags only, no duplicate keys, bounded size and expansion.

PyYAML's safe loader takes the last of two equal keys without a word and expands aliases
by reference, so a few hundred bytes of nested aliases ("billion laughs") become a value
whose every traversal (validation, an error message showing it) is exponential. Here the
composed node graph is checked first: duplicate keys, depth, and the number of nodes
once every alias is expanded, counted with one visit per distinct node.
"""

from __future__ import annotations

import yaml

from rocs.core.errors import RocsError
from rocs.core.limits import YAML_MAX_BYTES, YAML_MAX_DEPTH, YAML_MAX_NODES

# libyaml's loader, when present, reads a generated 10^4-instance catalog 4x faster.
_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def _where(node: yaml.Node) -> str:
    mark = node.start_mark
    return f"line {mark.line + 1}, column {mark.column + 1}"


def _key_text(node: yaml.Node) -> str:
    text = node.value if isinstance(node, yaml.ScalarNode) else f"<{node.id}>"
    return repr(text if len(text) <= 40 else text[:40] + "...")


def check_nodes(root: yaml.Node, where: str, *, max_nodes: int = YAML_MAX_NODES, max_depth: int = YAML_MAX_DEPTH) -> int:
    """Raise on a duplicate mapping key, nesting deeper than ``max_depth`` or more than
    ``max_nodes`` nodes with aliases expanded; return the expanded node count."""
    expanded: dict[int, int] = {}  # id(node) -> its expanded size, once known
    on_path: set[int] = set()

    def size(node: yaml.Node, depth: int) -> int:
        known = expanded.get(id(node))
        if known is not None:
            return known
        if depth > max_depth:
            raise RocsError(f"{where}: YAML nested deeper than {max_depth} levels at {_where(node)}")
        if id(node) in on_path:  # a recursive alias: its expansion is infinite
            raise RocsError(f"{where}: YAML alias at {_where(node)} refers to itself")
        on_path.add(id(node))
        total = 1
        if isinstance(node, yaml.MappingNode):
            seen: dict[tuple[str, str], yaml.Node] = {}
            for key, value in node.value:
                if isinstance(key, yaml.ScalarNode) and key.tag != "tag:yaml.org,2002:merge":
                    ident = (key.tag, key.value)
                    if ident in seen:
                        raise RocsError(
                            f"{where}: duplicate key {_key_text(key)} at {_where(key)} (first at {_where(seen[ident])}); "
                            "YAML would keep only the last"
                        )
                    seen[ident] = key
                total += size(key, depth + 1) + size(value, depth + 1)
                if total > max_nodes:
                    break
        elif isinstance(node, yaml.SequenceNode):
            for item in node.value:
                total += size(item, depth + 1)
                if total > max_nodes:
                    break
        on_path.discard(id(node))
        if total > max_nodes:
            raise RocsError(
                f"{where}: YAML expands to more than {max_nodes} nodes (aliases counted at every use); "
                "a document this large is refused"
            )
        expanded[id(node)] = total
        return total

    return size(root, 0)


def load_text(text: str, where: str):
    """Parse YAML ``text`` (from ``where``, for messages) into Python values."""
    if len(text) > YAML_MAX_BYTES:
        raise RocsError(f"{where}: {len(text)} characters of YAML, more than the limit {YAML_MAX_BYTES}")
    loader = _LOADER(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        check_nodes(node, where)
        return loader.construct_document(node)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        at = f"line {mark.line + 1}, column {mark.column + 1}" if mark else "somewhere"
        problem = getattr(exc, "problem", None) or str(exc)
        raise RocsError(f"{where}: malformed YAML at {at}: {problem}") from None
    except RecursionError:
        raise RocsError(f"{where}: YAML nested too deeply") from None
    finally:
        loader.dispose()
