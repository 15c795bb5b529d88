"""From/Goto tags: Simulink's wireless connections, resolved at flatten time into wires.

A block with a `goto_tag` (a Goto) sends the signal at its one input under that tag; a
block with a `from_tag` (a From) gives that signal at its one output. After flattening,
each From's wires start at the output driving its Goto, and both blocks are gone: they
cost nothing at run time. The From's output stays a name for the signal (an alias), so
it can be logged and plotted.

Which Goto a From sees depends on the Goto's `tag_visibility`, as Simulink's "tag
visibility":

- `local` (the default, as in Simulink): Froms in the same subsystem only;
- `scoped`: Froms in the same subsystem and in every subsystem inside it (Simulink
  declares this with a Goto Tag Visibility block; here the Goto says it);
- `global`: Froms anywhere in the diagram.

A From takes the Goto of its tag in its own subsystem, else the nearest scoped one in an
enclosing subsystem, else a global one. Two Gotos of one tag in one subsystem, or two
global Gotos of one tag, are refused, as is a From that sees no Goto.
"""

from __future__ import annotations

from ..errors import DiagramError, did_you_mean

VISIBILITIES = ("local", "scoped", "global")


def _scope_of(path: str) -> str:
    return path.rpartition("/")[0]


def _scope_text(scope: str) -> str:
    return f"subsystem '{scope}'" if scope else "the top level"


def resolve_tags(flat):
    """Replace the From/Goto blocks of a FlatDiagram by ordinary wires (in place)."""
    gotos = {p: b for p, b in flat.blocks.items() if getattr(b, "goto_tag", None) is not None}
    froms = {p: b for p, b in flat.blocks.items() if getattr(b, "from_tag", None) is not None}
    if not gotos and not froms:
        return
    where = {p: (f"{flat.origins[p]}: " if p in flat.origins else "") for p in (*gotos, *froms)}
    visibility_of = {p: getattr(b, "tag_visibility", "local") for p, b in gotos.items()}
    in_scope, in_global = {}, {}
    for path, blk in gotos.items():
        tag, visibility = blk.goto_tag, visibility_of[path]
        if visibility not in VISIBILITIES:
            raise DiagramError(f"{where[path]}Goto '{path}': tag visibility {visibility!r} is "
                               f"not one of {', '.join(VISIBILITIES)}")
        key = (_scope_of(path), tag)
        if key in in_scope:
            raise DiagramError(f"{where[path]}two Gotos with tag '{tag}' in "
                               f"{_scope_text(key[0])}: '{in_scope[key]}' and '{path}'")
        in_scope[key] = path
        if visibility == "global":
            if tag in in_global:
                raise DiagramError(f"{where[path]}two global Gotos with tag '{tag}': "
                                   f"'{in_global[tag]}' and '{path}'")
            in_global[tag] = path
    drivers = {}
    for w in flat.wires:
        if w.dst in gotos:
            if drivers.get(w.dst, (w.src, w.src_port)) != (w.src, w.src_port):
                first = "{}.{}".format(*drivers[w.dst])
                raise DiagramError(f"{where[w.dst]}input '{w.dst}.{w.dst_port}' (Goto) is driven "
                                   f"twice: by '{first}' and by '{w.src}.{w.src_port}'")
            drivers[w.dst] = (w.src, w.src_port)
    for path, blk in gotos.items():
        if path not in drivers:
            raise DiagramError(f"{where[path]}unconnected input '{path}.{blk.input_names()[0]}' "
                               f"(Goto, tag '{blk.goto_tag}'); connect the signal it sends")

    def goto_for(path):
        tag, scope = froms[path].from_tag, _scope_of(path)
        found = in_scope.get((scope, tag))
        while found is None and scope:
            scope = _scope_of(scope)
            candidate = in_scope.get((scope, tag))
            if candidate and visibility_of[candidate] != "local":
                found = candidate
        found = found or in_global.get(tag)
        if found is None:
            visible = sorted({t for (s, t), g in in_scope.items()
                              if s == _scope_of(path) or visibility_of[g] != "local"})
            raise DiagramError(f"{where[path]}From '{path}' (tag '{tag}'): no Goto with this tag "
                               f"in {_scope_text(_scope_of(path))}, nor a scoped one around it, "
                               f"nor a global one (a Goto is local to its subsystem unless its "
                               f"visibility is 'scoped' or 'global')."
                               + (did_you_mean(tag, visible) if visible else ""))
        return found

    sources = {}

    def source_of(path, chain=()):
        """The (block, port) a From's output stands for, through From → Goto chains."""
        if path in sources:
            return sources[path]
        if path in chain:
            loop = " -> ".join(f"'{p}'" for p in chain + (path,))
            raise DiagramError(f"{where[path]}From/Goto tags form a loop with no block in it: "
                               f"{loop}")
        src = drivers[goto_for(path)]
        if src[0] in froms:
            src = source_of(src[0], chain + (path,))
        sources[path] = src
        return src

    for path in froms:
        source_of(path)
    wires = []
    for w in flat.wires:
        if w.dst in gotos:
            continue
        if w.src in froms:
            w.src, w.src_port = sources[w.src]
        wires.append(w)
    flat.wires = wires
    for path in (*gotos, *froms):
        del flat.blocks[path]
    for alias, target in list(flat.aliases.items()):
        path, _, _ = target.rpartition(".")
        if path in froms:
            flat.aliases[alias] = "{}.{}".format(*sources[path])
    for path, blk in froms.items():
        flat.aliases[f"{path}.{blk.output_names()[0]}"] = "{}.{}".format(*sources[path])
