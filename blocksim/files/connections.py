"""Connection lines of a diagram file: chains 'a -> b.in1', 'sum -> acc -> v -> x'.

Each arrow joins an output (left) to an input (right). An element in the middle of a
chain is a block name alone: its single input receives the wire from the left, its
single output drives the next element. The last element may list several inputs,
separated by commas ('u -> sum.in1, scope'): one output fans out to all of them.
A mapping `{from: src, to: dst or [dst, ...]}` says the same without arrows.
"""

from __future__ import annotations


class ConnectionSyntaxError(ValueError):
    """A connection entry that is not 'src -> dst [-> dst ...]'."""


def parse_connection(entry) -> list[tuple[str, list[str]]]:
    """[(source, [destinations])] for one entry of a `connections:` list."""
    if isinstance(entry, dict):
        return [_from_mapping(entry)]
    if not isinstance(entry, str):
        raise ConnectionSyntaxError(f"a connection must be text like 'a -> b.in1' or a "
                                    f"mapping {{from: a, to: b.in1}}, got {entry!r}")
    parts = [p.strip() for p in entry.split("->")]
    if len(parts) < 2 or any(not p for p in parts):
        raise ConnectionSyntaxError(f"a connection must be 'source -> destination', got {entry!r}")
    pairs = []
    for i, (left, right) in enumerate(zip(parts, parts[1:])):
        if "," in left:
            raise ConnectionSyntaxError(f"only the last element of a chain may list several "
                                        f"inputs, got {left!r} in {entry!r}")
        last = i == len(parts) - 2
        dsts = [d.strip() for d in right.split(",")] if last else [right]
        if any(not d for d in dsts):
            raise ConnectionSyntaxError(f"empty destination in {entry!r}")
        if not last and "." in right:
            raise ConnectionSyntaxError(
                f"'{right}' in the middle of {entry!r} must be a block name alone (its single "
                f"input and output); write two connections to use named ports")
        pairs.append((left, dsts))
    return pairs


def _from_mapping(entry):
    keys = set(entry)
    if keys != {"from", "to"}:
        raise ConnectionSyntaxError(f"a connection mapping needs exactly the keys 'from' and "
                                    f"'to', got {sorted(map(str, keys))}")
    src, dst = entry["from"], entry["to"]
    dsts = [dst] if isinstance(dst, str) else dst
    if not isinstance(src, str) or not isinstance(dsts, list) or not dsts \
            or not all(isinstance(d, str) and d.strip() for d in dsts):
        raise ConnectionSyntaxError(f"'from' must be an output and 'to' an input or a list "
                                    f"of inputs, got {dict(entry)!r}")
    return src.strip(), [d.strip() for d in dsts]
