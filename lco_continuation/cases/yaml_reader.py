"""YAML text of a case file -> plain Python data, bounded before anything is built.

PyYAML's safe loader (libyaml's parser when PyYAML has it) with three changes: YAML 1.2 floats (``72e9`` is a number, YAML
1.1 reads it as text); a key given twice in one mapping is refused, naming its key path
and both lines (YAML leaves it undefined, PyYAML keeps the last); the node graph is
measured before it is turned into Python objects, so that aliases expanding to more
than :data:`MAX_VALUES` values (a "billion laughs" file), recursive aliases and nesting
deeper than :data:`MAX_DEPTH` are refused in time proportional to the file's size.
"""
from __future__ import annotations

import re

import yaml
from yaml.nodes import MappingNode, ScalarNode, SequenceNode

from .errors import CaseError, cut

#: values (scalars, lists, mappings) a case file may hold after alias expansion; the
#: cases in cases/ hold fewer than 200
MAX_VALUES = 100_000
#: nesting levels of lists and mappings at most (a case file needs five)
MAX_DEPTH = 32


class _CaseLoader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):
    """PyYAML's safe loader with YAML 1.2 floats: ``72e9`` and ``1.0e9`` are numbers
    (YAML 1.1 reads an exponent without a sign or without a dot as text)."""


_FLOAT = re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
    |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
    |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
    |[-+]?\.(?:inf|Inf|INF)
    |\.(?:nan|NaN|NAN))$""", re.X)
_CaseLoader.yaml_implicit_resolvers = {
    k: [(tag, rx) for tag, rx in v if tag != "tag:yaml.org,2002:float"]
    for k, v in yaml.SafeLoader.yaml_implicit_resolvers.copy().items()}
_CaseLoader.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT, list("-+0123456789."))

_MERGE = "tag:yaml.org,2002:merge"


def _line(node) -> int:
    return node.start_mark.line + 1


def _key_text(node) -> str:
    """A mapping key as a key-path part: a scalar's text (cut when long), else what it is
    (a list or mapping used as a key is not formatted: it may be an alias bomb)."""
    if isinstance(node, ScalarNode):
        return cut(node.value)
    kind = "list" if isinstance(node, SequenceNode) else "mapping"
    return f"({kind} key at line {_line(node)})"


class _Measure:
    """One walk over the node graph (each distinct node once): expanded size, depth,
    recursion and duplicate keys."""

    def __init__(self, source: str):
        self.source = source
        self.size = {}
        self.active = set()

    def fail(self, path, text):
        raise CaseError(f"{self.source}: {'.'.join(path) or '(top level)'}: {text}")

    def children(self, node, path):
        if isinstance(node, SequenceNode):
            return [(child, path + [str(i)]) for i, child in enumerate(node.value)]
        if not isinstance(node, MappingNode):
            return []
        first = {}
        out = []
        for key, value in node.value:
            name = _key_text(key)
            if key.tag != _MERGE:
                if name in first:
                    self.fail(path + [name], f"duplicate key at line {_line(key)} (first at "
                                             f"line {first[name]}): give each key once")
                first[name] = _line(key)
            out += [(key, path + [name]), (value, path + [name])]
        return out

    def walk(self, node, path) -> int:
        known = self.size.get(id(node))
        if known is not None:
            return known
        if id(node) in self.active:
            self.fail(path, f"recursive YAML alias at line {_line(node)}")
        if len(path) > MAX_DEPTH:
            self.fail(path[:4] + ["..."], f"nested more than {MAX_DEPTH} levels deep")
        self.active.add(id(node))
        total = 1
        for child, child_path in self.children(node, path):
            total += self.walk(child, child_path)
            if total > MAX_VALUES:
                self.fail(path, f"holds more than {MAX_VALUES} values with its YAML aliases "
                                f"expanded (line {_line(node)}); a case file holds a few hundred")
        self.active.discard(id(node))
        self.size[id(node)] = total
        return total


def read_yaml(text: str, source: str):
    """Parse case-file text into plain data; raise :class:`CaseError` on broken YAML,
    duplicate keys or an oversized alias expansion."""
    loader = _CaseLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        _Measure(source).walk(node, [])
        return loader.construct_document(node)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise CaseError(f"{source}: broken YAML{where}: {getattr(exc, 'problem', exc)}") from None
    except RecursionError:
        raise CaseError(f"{source}: broken YAML: nested too deeply") from None
    finally:
        loader.dispose()
