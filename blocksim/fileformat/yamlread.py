"""YAML read with a safe loader that remembers where each entry was written.

Mappings become `Map` (a dict with `.line` and `.lines[key]`), sequences `Seq` (a list
with `.line` and `.lines[i]`); lines are 1-based. A key written twice in one mapping
is an error (plain YAML keeps the last one silently). Only plain data is built: no
tags beyond YAML's standard scalars, no Python objects.
"""

from __future__ import annotations

import yaml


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


class _LineLoader(yaml.SafeLoader):
    """SafeLoader that builds Map/Seq and refuses duplicate keys."""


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
    """Parse one YAML document into Map/Seq/scalars (yaml.YAMLError, DuplicateKey)."""
    return yaml.load(text, Loader=_LineLoader)  # noqa: S506 - a SafeLoader subclass
