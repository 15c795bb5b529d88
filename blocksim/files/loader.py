"""Diagram files (YAML) → `Diagram`: `load(path, overrides)`. Format: docs/diagram-format.md.

A file has the sections `name`, `description`, `parameters` (numbers or expressions of
earlier parameters), `objects` (shared non-block things), `blocks`, `connections`,
`simulation` (default `simulate()` options) and `log` (signals to record). A block is
`{type: Gain, gain: 1 / m}`, an inline subsystem `{type: Subsystem, blocks, connections,
inputs, outputs, parameters}`, a subsystem from another file `{include: valve.yaml,
parameters: {...}}`. Every value goes through the restricted evaluator, never `eval`;
the YAML is read by a `yaml.SafeLoader` subclass. Each error is a `DiagramFileError`
naming the file and line of the offending entry.

`DiagramFile(path)` parses once; `.build(overrides)` makes a fresh Diagram, so a
changed parameter recomputes everything that depends on it.
"""

from __future__ import annotations

import copy
import os
from typing import Any

import numpy as np
import yaml

from ..diagram.builders import NAME_PATTERN, Diagram, Subsystem, split_endpoint
from ..diagram.conditional import CONDITION_KEYS
from ..errors import (BlocksimError, DiagramError, DiagramFileError, ExpressionLimit,
                      did_you_mean)
from .expressions import CONSTANTS, Expression, Unevaluated, work_budget
from ..diagram.flatten import find_endpoint
from .file_refs import FileRefused, read_text, resolve
from .overrides import parse_overrides, split_override
from .connections import ConnectionSyntaxError, parse_connection
from .settings import read_plots, read_simulation
from .values import describe_value as _kind
from .values import evaluate, plain
from .yamlread import DuplicateKey, Map, Seq, YamlLimit, read_yaml
from ..limits import MAX_ELEMENTS, MAX_INCLUDES, MAX_SUBSYSTEM_DEPTH, MAX_UNIT
from ..params import DiagramParameters, FilePath, Function, Ref
from ..registry import get_block_type, get_object_type, object_types, register_object_type

__all__ = ["load", "DiagramFile", "DiagramFileError", "object_types", "get_object_type",
           "register_object_type", "parse_overrides"]

TOP_KEYS = ("name", "description", "parameters", "objects", "blocks", "connections",
            "simulation", "log", "plots", "inputs", "outputs")
INLINE_KEYS = ("type", "description", "parameters", "objects", "blocks", "connections",
               "inputs", "outputs") + CONDITION_KEYS
INCLUDE_KEYS = ("include", "parameters") + CONDITION_KEYS
MAX_DEPTH = MAX_SUBSYSTEM_DEPTH   # nesting of subsystems
_NAME = NAME_PATTERN    # the same rule as Diagram.add's


def load(path: str | os.PathLike, overrides: dict[str, Any] | None = None, *,
         allow_outside: bool = False) -> Diagram:
    """Read the diagram file `path`; `overrides` {'k': 8, 'valve.tau': '2*tau'} change
    parameters ('name') or block parameters ('block.param', 'sub/block.param') first.
    `allow_outside`: let the file name files outside its folder (absolute, `..`)."""
    return DiagramFile(path, allow_outside=allow_outside).build(overrides)


class DiagramFile:
    """A parsed diagram file; `build(overrides)` returns a new Diagram each call."""

    def __init__(self, path: str | os.PathLike, *, allow_outside: bool = False) -> None:
        self.path = os.fspath(path)
        self.allow_outside = allow_outside
        self.doc = _read(self.path)
        _check_keys(self.doc, TOP_KEYS, self.path, "the diagram file")

    def build(self, overrides: dict[str, Any] | None = None) -> Diagram:
        with work_budget():
            return _Builder(self.path, overrides, self.allow_outside).top(self.doc)


# ---- reading and small checks -------------------------------------------------------
def _read(path, include_file=None, include_line=None, sections=TOP_KEYS,
          kind="a diagram file") -> Map:
    """Parse one file; a missing included file is reported at its `include:` line.

    A file that is not `kind` (not YAML, not a mapping, none of the `sections`) is
    refused without quoting its content: it may be any file the diagram names."""
    try:
        text = read_text(path)
    except FileNotFoundError:
        if include_file:
            raise DiagramFileError(f"included file '{path}' not found", include_file,
                                   include_line) from None
        raise DiagramFileError("file not found", path) from None
    except (OSError, UnicodeDecodeError, ValueError) as exc:   # ValueError: FileRefused
        raise DiagramFileError(f"cannot read the file: {exc}", path, None) from None
    diagram_name = path.endswith((".yaml", ".yml"))
    try:
        doc = read_yaml(text)
    except DuplicateKey as dup:
        raise DiagramFileError(f"duplicate key '{dup.key}' (first written at line "
                               f"{dup.first_line}); YAML would silently keep only the last",
                               path, dup.line) from None
    except YamlLimit as exc:
        raise DiagramFileError(f"{exc} (see 'Limits' in docs/diagram-format.md)", path,
                               exc.line) from None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        what = " ".join(str(p) for p in (exc.context, exc.problem) if p)
        if not diagram_name:   # YAML's message may quote the file
            what = "not a diagram file (not YAML)"
        raise DiagramFileError(f"YAML syntax error: {what}", path,
                               mark.line + 1 if mark else None) from None
    except (yaml.YAMLError, ValueError, TypeError, OverflowError) as exc:
        raise DiagramFileError(f"YAML error: {exc}" if diagram_name else
                               "not a diagram file (not YAML)", path) from None
    except RecursionError:
        raise DiagramFileError("the YAML is nested too deeply", path) from None
    if doc is None:
        raise DiagramFileError("the file is empty", path, None)
    if not isinstance(doc, Map) or not any(key in sections for key in doc):
        got = "a mapping without any of them" if isinstance(doc, Map) else _shape_of(doc)
        raise DiagramFileError(f"{kind} must be a mapping of sections "
                               f"({', '.join(sections[:6])}, ...), got {got}", path, 1)
    return doc


def _shape_of(value) -> str:
    """What a value is, without quoting it (it may come from any file)."""
    if isinstance(value, list):
        return "a list"
    if isinstance(value, str):
        return "a text"
    return "a number" if isinstance(value, (int, float)) else "a single value"


def _check_keys(m: Map, allowed, file, what):
    for key in m:
        if key not in allowed:
            raise DiagramFileError(f"unknown key {key!r} in {what}."
                                   + did_you_mean(str(key), allowed), file, m.line_of(key))


class _Scope:
    """Where names resolve: the file, parameters, objects, include chain, block path."""

    def __init__(self, file, env, objects, stack, path):
        self.file, self.env, self.objects, self.stack, self.path = file, env, objects, stack, path


# ---- building -------------------------------------------------------------------------
class _Builder:
    def __init__(self, path, overrides, allow_outside=False):
        self.path = path
        self.allow_outside = allow_outside
        self.includes = 0                   # includes so far, counted with repeats
        self.docs: dict[str, Map] = {}      # included files, each parsed once
        self.overrides = {}
        for key, raw in (overrides or {}).items():
            self.overrides[split_override(key, path)] = (key, raw)
        self.used = set()
        self.seen: dict[tuple, set] = {}    # block path -> parameter names it accepts

    def fail(self, message, file, line):
        raise DiagramFileError(message, file, line)

    # -- top level
    def top(self, doc: Map) -> Diagram:
        file = self.path
        name, description = doc.get("name"), doc.get("description")   # `key:` alone is None
        name = os.path.splitext(os.path.basename(file))[0] if name is None else name
        description = "" if description is None else description
        for key, value in (("name", name), ("description", description)):
            if not isinstance(value, str):
                self.fail(f"'{key}' must be text, got {_kind(value)}", file, doc.line_of(key))
        texts = {}
        env, own = self.parameters(self.section(doc, "parameters", Map, file), {}, {}, file, (),
                                   texts)
        objects = self.objects(self.section(doc, "objects", Map, file), env, {}, file,
                               keep_text=True)
        scope = _Scope(file, env, objects, (os.path.abspath(file),), ())
        is_sub = "inputs" in doc or "outputs" in doc
        diagram = Subsystem(name, description) if is_sub else Diagram(name, description)
        self.fill(diagram, doc, scope)
        diagram.parameters, diagram.expressions = own, texts
        diagram.objects = objects
        section = self.section(doc, "simulation", Map, file)
        diagram.simulation = self.simulation(section, env, file)
        diagram.simulation_expressions = {
            k: (plain(raw), diagram.simulation[k]) for k, raw in section.items()
            if isinstance(diagram.simulation.get(k), (int, float)) and _has_text(raw)}
        diagram.log = self.log(diagram, self.section(doc, "log", Seq, file), file)
        diagram.plots = self.plots(self.section(doc, "plots", Map, file), file)
        self.check_overrides_used()
        return diagram

    def section(self, doc: Map, key, typ, file):
        value = doc.get(key)
        if value is None:
            return typ(line=doc.line_of(key))
        if not isinstance(value, typ):
            want = "a mapping" if typ is Map else "a list"
            self.fail(f"'{key}' must be {want}, got {_kind(value)}", file, doc.line_of(key))
        return value

    def parameters(self, section: Map, base_env, given, file, path, texts, given_texts=None,
                   outer_env=None):
        """Evaluate a `parameters:` section in order over `base_env`; `given` (already
        evaluated, from an include) and --set overrides replace the file's values.

        `texts` receives name -> (text, value) for each value written as an expression, for
        `dump`: evaluated over `outer_env` (the including scope, where an inline copy of an
        included file is evaluated) and the earlier parameters, the text gives the value.
        `given_texts`: the include's own texts of `given`."""
        env, own = dict(base_env), {}
        self.seen.setdefault(path, set()).update(k for k in section if isinstance(k, str))
        for name, raw in section.items():
            line = section.line_of(name)
            if not isinstance(name, str) or not _NAME.match(name) or name.startswith("__"):
                self.fail(f"invalid parameter name {name!r}: use letters, digits and '_'",
                          file, line)
            if name in CONSTANTS:
                self.fail(f"parameter '{name}' would hide the constant of that name", file, line)
            key, label = (path, name), f"parameter '{name}'"
            try:
                if key in self.overrides:
                    self.used.add(key)
                    label += f" (--set {self.overrides[key][0]})"
                    text = self.overrides[key][1]
                    value = evaluate(text, env)
                elif name in given:
                    text, value = (given_texts or {}).get(name), given[name]
                else:
                    text = raw
                    _check_expressions(raw, env)   # a typo or a refused construct: now
                    try:
                        value = evaluate(raw, env)
                    except ExpressionLimit:        # the work a file asks for: refused now
                        raise
                    except BlocksimError as exc:   # a value: an error only where it is read
                        value = Unevaluated(raw, f"{label} ({file}:{line}): {exc}")
            except BlocksimError as exc:
                self.fail(f"{label}: {exc}", file, line)
            env[name] = own[name] = value
            if type(value) is Unevaluated:
                continue
            if _has_text(text) and (outer_env is None or
                                    _gives(text, {**outer_env, **own}, value)):
                texts[name] = (plain(text), value)
        return env, own

    def objects(self, section: Map, env, outer, file, keep_text=False):
        """Build the `objects:` section; with keep_text (the file's top level, where `dump`
        writes every object) each remembers its entry's text for dump."""
        objects = dict(outer)
        for name, entry in section.items():
            line = section.line_of(name)
            if not isinstance(name, str) or not _NAME.match(name):
                self.fail(f"invalid object name {name!r}", file, line)
            if not isinstance(entry, Map) or not isinstance(entry.get("type"), str):
                self.fail(f"object '{name}' must be a mapping with a 'type', got {_kind(entry)}",
                          file, line)
            try:
                cls = get_object_type(entry["type"])
            except BlocksimError as exc:
                self.fail(f"object '{name}': {exc}", file, entry.line_of("type"))
            data = {k: plain(v) for k, v in entry.items() if k != "type"}

            def ev(value, _env=env):
                return evaluate(value, _env)
            try:
                if hasattr(cls, "from_config"):
                    obj = cls.from_config(data, ev)
                else:
                    obj = cls(**{str(k): ev(v) for k, v in data.items()})
            except BlocksimError as exc:
                self.fail(f"object '{name}' ({cls.__name__}): {exc}", file, line)
            except Exception as exc:  # a library class's own complaint about bad data
                self.fail(f"object '{name}' ({cls.__name__}) could not be built: "
                          f"{type(exc).__name__}: {exc}", file, line)
            if keep_text and hasattr(obj, "to_config"):
                try:
                    obj._file_config = (data, copy.deepcopy(obj.to_config()))
                except (AttributeError, TypeError):    # a class that takes no attributes
                    pass
            objects[name] = obj
        return objects

    # -- blocks and wiring
    def fill(self, container: Diagram, doc: Map, scope: _Scope):
        file = scope.file
        blocks = self.section(doc, "blocks", Map, file)
        for name, entry in blocks.items():
            line = blocks.line_of(name)
            if not isinstance(name, str) or not _NAME.match(name):
                self.fail(f"invalid block name {name!r}: use letters, digits and '_', starting "
                          f"with a letter or '_'", file, line)
            if not isinstance(entry, Map):
                self.fail(f"block '{name}' must be a mapping with a 'type' (or an 'include'), "
                          f"got {_kind(entry)}", file, line)
            path = scope.path + (name,)
            if len(path) > MAX_DEPTH:
                self.fail(f"subsystems are nested more than {MAX_DEPTH} deep", file, line)
            if "include" in entry:
                item = self.include(name, entry, scope, path, line)
            elif "type" not in entry:
                self.fail(f"block '{name}' has no 'type' (nor an 'include')", file, line)
            elif entry["type"] == "Subsystem":
                item = self.inline(name, entry, scope, path)
            else:
                item = self.block(name, entry, scope, path, line)
            try:
                container.add(name, item, origin=f"{file}:{line}")
            except DiagramError as exc:
                self.fail(str(exc), file, line)
        connections = self.section(doc, "connections", Seq, file)
        for i, entry in enumerate(connections):
            line = connections.line_of(i)
            try:
                pairs = parse_connection(entry)
            except ConnectionSyntaxError as exc:
                self.fail(str(exc), file, line)
            for src, dsts in pairs:
                self.endpoint(container, src, "from", file, line)
                for dst in dsts:
                    self.endpoint(container, dst, "to", file, line)
                try:
                    container.connect(src, *dsts, origin=f"{file}:{line}")
                except DiagramError as exc:
                    self.fail(str(exc), file, line)
        if isinstance(container, Subsystem):
            self.exports(container, doc, file)

    def exports(self, sub: Subsystem, doc: Map, file):
        inputs = self.section(doc, "inputs", Map, file)
        for name, dsts in inputs.items():
            line = inputs.line_of(name)
            dsts = [dsts] if isinstance(dsts, str) else dsts
            if not isinstance(dsts, list) or not all(isinstance(d, str) for d in dsts):
                self.fail(f"input '{name}' must list the inner inputs it feeds, got "
                          f"{_kind(dsts)}", file, line)
            for dst in dsts:
                self.endpoint(sub, dst, "to", file, line)
            try:
                sub.add_input(name, *dsts)
            except DiagramError as exc:
                self.fail(str(exc), file, line)
        outputs = self.section(doc, "outputs", Map, file)
        for name, src in outputs.items():
            line = outputs.line_of(name)
            if not isinstance(src, str):
                self.fail(f"output '{name}' must name the inner output that drives it, got "
                          f"{_kind(src)}", file, line)
            self.endpoint(sub, src, "from", file, line)
            try:
                sub.add_output(name, src)
            except DiagramError as exc:
                self.fail(str(exc), file, line)

    def endpoint(self, container: Diagram, text, role, file, line):
        """Check that 'block', 'block.port' or (as a source) 'sub/block.port' exists."""
        try:
            name, _ = split_endpoint(text)
            if role == "to" and "/" in name:
                self.fail(f"connection to '{text}': an inner input is fed through its "
                          f"subsystem's exported input, not by its path", file, line)
            find_endpoint(container, text, role)
        except DiagramError as exc:
            self.fail(str(exc), file, line)

    def block(self, name, entry: Map, scope: _Scope, path, line):
        file = scope.file
        type_name = entry["type"]
        if not isinstance(type_name, str):
            self.fail(f"block '{name}': 'type' must be a block type name, got "
                      f"{_kind(type_name)}", file, entry.line_of("type"))
        try:
            cls = get_block_type(type_name)
        except BlocksimError as exc:
            self.fail(f"block '{name}': {exc}", file, entry.line_of("type"))
        params = cls.parameter_specs()
        self.seen[path] = {n for n, p in params.items()
                           if not isinstance(p.kind, DiagramParameters)}
        valid = f" {type_name}'s parameters: {', '.join(params) or '(none)'}."
        zc = entry.get("zero_crossings", True)
        if "zero_crossings" in entry and "zero_crossings" not in params \
                and not isinstance(zc, bool):
            self.fail(f"block '{name}' ({type_name}): 'zero_crossings' must be on or off, got "
                      f"{_kind(zc)}", file, entry.line_of("zero_crossings"))
        for key in entry:
            if key not in ("type", "zero_crossings", "unit") and key not in params:
                hint = did_you_mean(str(key), params)
                hint = hint if hint.startswith(" Did") else ""
                self.fail(f"block '{name}' ({type_name}): unknown parameter {key!r}.{hint}"
                          + valid, file, entry.line_of(key))
        kwargs, texts = {}, {}
        for pname, param in params.items():
            if isinstance(param.kind, DiagramParameters):
                if pname in entry:
                    self.fail(f"block '{name}' ({type_name}): parameter '{pname}' is filled in "
                              f"from the file's 'parameters:'; it cannot be given",
                              file, entry.line_of(pname))
                kwargs[pname] = dict(scope.env)
                continue
            okey = (path, pname)
            if okey in self.overrides:
                self.used.add(okey)
                raw, where = self.overrides[okey][1], f"--set {self.overrides[okey][0]}"
            elif pname in entry:
                raw, where = entry[pname], None
            elif param.required:
                self.fail(f"block '{name}' ({type_name}): missing required parameter '{pname}' "
                          f"({param.doc})." + valid, file, line)
            else:
                continue
            kwargs[pname] = self.value(name, type_name, param, raw, scope,
                                       entry.line_of(pname) if pname in entry else line, where)
            if (param.kind.evaluated and _has_text(raw)) or (
                    param.kind.values_evaluated and isinstance(raw, dict)
                    and _has_text(list(raw.values()))):
                texts[pname] = plain(raw)
        try:
            block = cls(**kwargs)
            # for dump: each parameter's text in the file, with the value it gave
            block._expressions = {k: (text, getattr(block, k)) for k, text in texts.items()}
        except BlocksimError as exc:
            self.fail(f"block '{name}': {exc}", file, line)
        except Exception as exc:  # a library block's own complaint about a value
            self.fail(f"block '{name}' ({type_name}) could not be built: "
                      f"{type(exc).__name__}: {exc}", file, line)
        block.zero_crossings_enabled = zc is not False   # Simulink's per-block switch
        if "unit" in entry and "unit" not in params:
            block.output_units = self.units(name, type_name, block, entry["unit"], file,
                                            entry.line_of("unit"))
        return block

    def units(self, name, type_name, block, raw, file, line) -> dict:
        """A block's `unit:`: text for its one output, or {port: unit} (plot axes only)."""
        ports = block.output_names()
        where = f"block '{name}' ({type_name}): 'unit'"
        if isinstance(raw, str):
            if len(ports) != 1:
                listed = ", ".join(ports) or "no outputs"
                self.fail(f"{where} as one text needs a block with one output; it has "
                          f"{listed}: give {{port: unit}}", file, line)
            raw = Map({ports[0]: raw}, line=line, lines={ports[0]: line})
        if not isinstance(raw, Map):
            self.fail(f"{where} must be a unit like 'm/s' or {{port: unit}}, got {_kind(raw)}",
                      file, line)
        units = {}
        for port, unit in raw.items():
            if port not in ports:
                self.fail(f"{where}: no output '{port}'." + did_you_mean(str(port), ports),
                          file, raw.line_of(port))
            if not isinstance(unit, str) or not unit.strip() or len(unit) > MAX_UNIT:
                self.fail(f"{where} of '{port}' must be a unit's text (at most {MAX_UNIT} "
                          f"characters), got {_kind(unit)}", file, raw.line_of(port))
            units[port] = unit.strip()
        return units

    def value(self, name, type_name, param, raw, scope, line, where):
        """A block parameter's value as its kind reads it."""
        label = f"block '{name}' ({type_name}) parameter '{param.name}'"
        if where:
            label += f" ({where})"
        kind = param.kind
        try:
            if kind.evaluated:
                return evaluate(raw, scope.env)
            if isinstance(kind, Function):
                self.fail(f"{label} takes a Python callable, which a diagram file cannot hold; "
                          f"build this block through the Python API", scope.file, line)
            if isinstance(kind, Ref):
                if raw is None:
                    return None
                if not isinstance(raw, str) or raw not in scope.objects:
                    self.fail(f"{label}: no object {_kind(raw)} in 'objects'."
                              + did_you_mean(str(raw), scope.objects), scope.file, line)
                return scope.objects[raw]
            if kind.values_evaluated and isinstance(raw, dict):
                return {k: evaluate(v, scope.env) for k, v in raw.items()}
            if isinstance(kind, FilePath) and isinstance(raw, str) and raw.strip():
                # relative to the file that names it; absolute, so a dump elsewhere still works
                return os.path.abspath(self.resolve(raw, scope.file, line))
            return plain(raw)
        except DiagramFileError:
            raise
        except BlocksimError as exc:
            self.fail(f"{label}: {exc}", scope.file, line)

    def inline(self, name, entry: Map, scope: _Scope, path):
        file = scope.file
        _check_keys(entry, INLINE_KEYS, file, f"subsystem '{name}'")
        description = entry.get("description", "")
        texts = {}
        env, own = self.parameters(self.section(entry, "parameters", Map, file), scope.env, {},
                                   file, path, texts)
        objects = self.objects(self.section(entry, "objects", Map, file), env, scope.objects, file)
        sub = self.subsystem(name, description, entry, scope.env, file)
        self.fill(sub, entry, _Scope(file, env, objects, scope.stack, path))
        sub.parameters, sub.objects, sub.expressions = own, objects, texts
        return sub

    def include(self, name, entry: Map, scope: _Scope, path, line):
        file = scope.file
        _check_keys(entry, INCLUDE_KEYS, file, f"included subsystem '{name}'")
        ref = entry["include"]
        if not isinstance(ref, str) or not ref.strip():
            self.fail(f"block '{name}': 'include' must be a file name, got {_kind(ref)}",
                      file, line)
        target, absolute, doc = self.included(name, ref, scope, line)
        passed = self.section(entry, "parameters", Map, file)
        defaults = self.section(doc, "parameters", Map, target)
        given = {}
        for pname, raw in passed.items():
            pline = passed.line_of(pname)
            if pname not in defaults:
                self.fail(f"included subsystem '{name}' ({ref}) has no parameter {pname!r}."
                          + did_you_mean(str(pname), defaults), file, pline)
            try:
                given[pname] = evaluate(raw, scope.env)
            except BlocksimError as exc:
                self.fail(f"parameter '{pname}' of '{name}': {exc}", file, pline)
        texts = {}
        env, own = self.parameters(defaults, {}, given, target, path, texts, plain(passed),
                                   scope.env)
        objects = self.objects(self.section(doc, "objects", Map, target), env, {}, target)
        description = doc.get("description", "")
        sub = self.subsystem(name, description, entry, scope.env, file)
        self.fill(sub, doc, _Scope(target, env, objects, scope.stack + (absolute,), path))
        sub.parameters, sub.objects, sub.source, sub.expressions = own, objects, target, texts
        return sub

    def subsystem(self, name, description, entry: Map, env, file) -> Subsystem:
        """A new Subsystem with the conditional keys of its entry (enable, trigger, reset,
        action, ...; docs/diagram-format.md, "Conditional subsystems")."""
        settings = {}
        for key in CONDITION_KEYS:
            if key not in entry:
                continue
            raw = plain(entry[key])
            if key == "initial_outputs" and isinstance(raw, dict):
                try:
                    raw = {port: evaluate(value, env) for port, value in raw.items()}
                except BlocksimError as exc:
                    self.fail(f"subsystem '{name}': initial_outputs: {exc}", file,
                              entry.line_of(key))
            settings[key] = raw
        try:
            return Subsystem(name, description if isinstance(description, str) else "",
                             **settings)
        except DiagramError as exc:
            named = [k for k in settings if f" {k}" in str(exc)] or list(settings)
            self.fail(str(exc), file, entry.line_of(named[0]) if named else entry.line)

    # -- files the diagram names (docs/diagram-format.md, "Files")
    def resolve(self, ref, file, line):
        try:
            return resolve(ref, file, os.path.dirname(os.path.abspath(self.path)),
                           self.allow_outside)
        except FileRefused as exc:
            self.fail(str(exc), file, line)

    def included(self, name, ref, scope, line):
        """(path, absolute path, parsed document) of an include; each file parsed once."""
        file = scope.file
        target = self.resolve(ref, file, line)
        absolute = os.path.abspath(target)
        if absolute in scope.stack:
            chain = " -> ".join(os.path.basename(p) for p in scope.stack + (absolute,))
            self.fail(f"block '{name}': '{ref}' includes itself ({chain})", file, line)
        self.includes += 1
        if self.includes > MAX_INCLUDES:
            self.fail(f"block '{name}': more than {MAX_INCLUDES} includes in one diagram "
                      "(counted with repeats; see 'Limits' in docs/diagram-format.md)", file, line)
        if absolute not in self.docs:
            self.docs[absolute] = _read(target, file, line)
            _check_keys(self.docs[absolute], TOP_KEYS, target, "the included file")
        return target, absolute, self.docs[absolute]

    # -- run settings
    def simulation(self, section: Map, env, file) -> dict:
        return read_simulation(section, env, file, self.fail)

    def plots(self, section: Map, file) -> dict:
        return read_plots(section, file, self.fail)

    def log(self, diagram, section: Seq, file) -> list:
        names = []
        for i, entry in enumerate(section):
            line = section.line_of(i)
            if not isinstance(entry, str):
                self.fail(f"a 'log' entry must be a signal name like 'x.out', got {_kind(entry)}",
                          file, line)
            self.endpoint(diagram, entry, "from", file, line)
            names.append(entry.strip())
        return names

    def check_overrides_used(self):
        for key, (text, _) in self.overrides.items():
            if key in self.used:
                continue
            path, pname = key
            if path not in self.seen:
                paths = ["/".join(p) for p in self.seen if p]
                where = "/".join(path)
                self.fail(f"--set {text}: no block or subsystem '{where}'."
                          + did_you_mean(where, paths), self.path, None)
            owner = f"block '{'/'.join(path)}'" if path else "the diagram"
            self.fail(f"--set {text}: {owner} has no parameter '{pname}'."
                      + did_you_mean(pname, self.seen[path]), self.path, None)


def _check_expressions(raw, env):
    """Build (without evaluating) every expression of a value: syntax, refused constructs
    and unknown names fail here (at most MAX_ELEMENTS items are looked at; evaluation
    refuses a larger list)."""
    todo, seen, names = [raw], 0, set(env)
    while todo and seen <= MAX_ELEMENTS:
        item = todo.pop()
        seen += 1
        if isinstance(item, str):
            Expression(item, allowed=names)
        elif isinstance(item, (list, tuple)):
            todo.extend(item)
        elif isinstance(item, int) and not isinstance(item, bool):
            evaluate(item, {})                # a literal too large for a float


def _has_text(raw) -> bool:
    """Whether a raw value holds expression text (which `dump` keeps), not just numbers."""
    if isinstance(raw, str):
        return True
    return isinstance(raw, (list, tuple)) and any(_has_text(v) for v in raw)


def _gives(text, env, value) -> bool:
    """Whether `text` evaluates to `value` over `env` (as in an inline copy of an include)."""
    try:
        return same_value(evaluate(text, env), value)
    except BlocksimError:
        return False


def same_value(a, b) -> bool:
    """Equal values of a parameter: the same numbers and shape, or equal plain data."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.shape(a) == np.shape(b) and bool(np.array_equal(a, b))
    try:
        return bool(a == b) and type(a) is type(b)
    except (TypeError, ValueError):
        return False
