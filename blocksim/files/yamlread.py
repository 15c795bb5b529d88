"""YAML read with a safe loader that remembers where each entry was written.

Mappings become `Map` (a dict with `.line` and `.lines[key]`), sequences `Seq` (a list
with `.line` and `.lines[i]`); lines are 1-based. A key written twice in one mapping
is an error (plain YAML keeps the last one silently). Only plain data is built: no
tags beyond YAML's standard scalars, no Python objects.

The work is bounded while composing, before anything is built (blocksim/limits.py):
nesting deeper than MAX_YAML_DEPTH is refused before PyYAML recurses, and so are more
than MAX_YAML_NODES nodes, or aliases (and '<<' merges, which are aliases) that would
add more than MAX_ALIAS_NODES nodes when expanded.
"""

from __future__ import annotations

import copy
import functools

import yaml

from ..limits import MAX_ALIAS_NODES, MAX_YAML_DEPTH, MAX_YAML_NODES


class Map(dict):
    """A mapping read from YAML: `line` of its first entry, `lines[key]` of each key."""

    def __init__(self, *args, line=None, lines=None, **kwargs):
        super().__init__(*args, **kwargs)
        self.line = line
        self.lines = dict(lines or {})

    def line_of(self, key):
        return self.lines.get(key, self.line)


class Seq(list):
    """A sequence read from YAML: `line` of its start, `lines[i]` of each item."""

    def __init__(self, *args, line=None, lines=None):
        super().__init__(*args)
        self.line = line
        self.lines = list(lines or [])

    def line_of(self, index):
        return self.lines[index] if 0 <= index < len(self.lines) else self.line


class DuplicateKey(Exception):
    """A key written twice in one mapping."""

    def __init__(self, key, line, first_line):
        super().__init__(key)
        self.key, self.line, self.first_line = key, line, first_line


class YamlLimit(ValueError):
    """A YAML document beyond one of the limits; `line` (1-based) says where."""

    def __init__(self, message, line):
        super().__init__(message)
        self.line = line


class _LineLoader(yaml.SafeLoader):
    """SafeLoader that builds Map/Seq, refuses duplicate keys and bounds the work."""

    def __init__(self, stream):
        super().__init__(stream)
        self._depth = 0
        self._nodes = 0       # distinct nodes composed
        self._added = 0       # nodes that expanding the aliases adds
        self._sizes = {}      # id(node) -> its size with aliases expanded

    def fetch_flow_collection_start(self, TokenClass):
        # the scanner's work per token grows with the flow depth: stop it first
        if self.flow_level >= MAX_YAML_DEPTH:
            raise YamlLimit(f"lists and mappings are nested more than {MAX_YAML_DEPTH} deep",
                            self.get_mark().line + 1)
        super().fetch_flow_collection_start(TokenClass)

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            line = self.peek_event().start_mark.line + 1
            node = super().compose_node(parent, index)
            self._added += self._sizes.get(id(node), 1)
            if self._added > MAX_ALIAS_NODES:
                raise YamlLimit(f"aliases ('*name', '<<') would add more than {MAX_ALIAS_NODES} "
                                "nodes when expanded", line)
            return node
        line = self.peek_event().start_mark.line + 1
        self._depth += 1
        if self._depth > MAX_YAML_DEPTH:
            raise YamlLimit(f"lists and mappings are nested more than {MAX_YAML_DEPTH} deep", line)
        self._nodes += 1
        if self._nodes > MAX_YAML_NODES:
            raise YamlLimit(f"the file has more than {MAX_YAML_NODES} YAML nodes", line)
        node = super().compose_node(parent, index)
        self._depth -= 1
        size = 1
        if isinstance(node, yaml.SequenceNode):
            size += sum(self._sizes.get(id(child), 1) for child in node.value)
        elif isinstance(node, yaml.MappingNode):
            size += sum(self._sizes.get(id(k), 1) + self._sizes.get(id(v), 1)
                        for k, v in node.value)
        self._sizes[id(node)] = size
        return node


def _construct_mapping(loader, node, deep=False):
    own = sum(1 for k, _ in node.value if k.tag != "tag:yaml.org,2002:merge")
    loader.flatten_mapping(node)   # '<<' merge keys: merged entries first, then our own
    own_start = len(node.value) - own
    result = Map(line=node.start_mark.line + 1)
    own_keys = set()
    for i, (key_node, value_node) in enumerate(node.value):
        key = loader.construct_object(key_node, deep=True)
        line = key_node.start_mark.line + 1
        try:
            hash(key)
        except TypeError:
            raise yaml.constructor.ConstructorError(
                "while constructing a mapping", node.start_mark,
                "found an unhashable key", key_node.start_mark) from None
        if i >= own_start:
            if key in own_keys:
                raise DuplicateKey(key, line, result.lines[key])
            own_keys.add(key)
        result[key] = loader.construct_object(value_node, deep=True)
        result.lines[key] = line
    return result


def _construct_sequence(loader, node, deep=False):
    items = [loader.construct_object(child, deep=True) for child in node.value]
    return Seq(items, line=node.start_mark.line + 1,
               lines=[child.start_mark.line + 1 for child in node.value])


_LineLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
_LineLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_SEQUENCE_TAG, _construct_sequence)


def read_yaml(text: str):
    """Parse one YAML document into Map/Seq/scalars (yaml.YAMLError, DuplicateKey): a
    copy of the text's parse, made once per process (a study's members read the same
    included files; parsing them was a third of a flagship member's time)."""
    return copy.deepcopy(_parsed(text))


@functools.lru_cache(maxsize=64)
def _parsed(text: str):
    return yaml.load(text, Loader=_LineLoader)  # noqa: S506 - a SafeLoader subclass
