"""Scenario files: TOML read, checked against a schema, resolved to SI.

A scenario file names its kind in ``[scenario] kind = ...``; the kind decides
which sections and keys are allowed (:data:`SCHEMAS`, filled by the modules
that run each kind). Values accept SI numbers or strings with units. Unknown
sections or keys are errors that name the key, its line, and the nearest valid
key; a malformed file names the line TOML stopped at.
"""

from __future__ import annotations

import difflib
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .units import UnitError, parse_quantity

__all__ = [
    "Field",
    "Scenario",
    "ScenarioError",
    "SCHEMAS",
    "load_scenario",
    "register_kind",
]


class ScenarioError(ValueError):
    """A scenario file that cannot be used; the message says where and why."""


@dataclass(frozen=True)
class Field:
    """One allowed key of a scenario section.

    Attributes
    ----------
    default : Any
        Value when the key is absent; ``REQUIRED`` makes the key mandatory.
    unit : str or None
        SI unit of a quantity ("" for a plain number); None for a non-numeric
        value (string, bool, integer).
    kind : type or None
        Python type of a non-numeric value (str, bool, int).
    many : bool
        The value is a list of such values.
    choices : tuple
        Allowed values of a string.
    doc : str
        One line for ``railride validate`` and the docs.
    """

    default: Any
    unit: str | None = None
    kind: type | None = None
    many: bool = False
    choices: tuple = ()
    doc: str = ""


REQUIRED = object()

#: Schema of each scenario kind: {kind: {section: {key: Field}}}.
SCHEMAS: dict[str, dict[str, dict[str, Field]]] = {}

_SCENARIO_SECTION = {
    "name": Field(REQUIRED, kind=str, doc="name of the scenario (folder in results/)"),
    "kind": Field(REQUIRED, kind=str, doc="what the scenario runs"),
    "description": Field("", kind=str, doc="one paragraph for the report"),
}


def register_kind(kind: str, sections: dict[str, dict[str, Field]]) -> None:
    """Declare the sections and keys a scenario kind accepts."""
    SCHEMAS[kind] = {"scenario": _SCENARIO_SECTION, **sections}


@dataclass(frozen=True)
class Scenario:
    """A checked scenario with every value resolved to SI.

    Attributes
    ----------
    name : str
        Scenario name.
    kind : str
        Scenario kind (a key of :data:`SCHEMAS`).
    path : pathlib.Path or None
        File it came from.
    values : dict
        {section: {key: value}} with defaults filled in, quantities in SI.
    source : str
        The file's text, kept for the run record.
    """

    name: str
    kind: str
    path: Path | None
    values: dict[str, dict[str, Any]]
    source: str = field(default="", repr=False)

    def section(self, name: str) -> dict[str, Any]:
        """Resolved values of one section."""
        return self.values[name]


def _suggest(word: str, options) -> str:
    close = difflib.get_close_matches(word, list(options), n=1, cutoff=0.5)
    if close:
        return f"; did you mean {close[0]!r}?"
    return "; allowed: " + ", ".join(options)


def _line_of(text: str, section: str | None, key: str) -> int | None:
    """Best-effort line number of ``key`` (inside ``[section]``) in ``text``."""
    current = None
    key_pattern = re.compile(rf"^\s*[\"']?{re.escape(key)}[\"']?\s*=")
    for number, line in enumerate(text.splitlines(), start=1):
        header = re.match(r"^\s*\[+\s*([^\]]+?)\s*\]+", line)
        if header:
            current = header.group(1)
            if section is None and current == key:
                return number
            continue
        if current == section and key_pattern.match(line):
            return number
    return None


def _where(path, text, section, key) -> str:
    line = _line_of(text, section, key)
    name = path if path is not None else "<scenario>"
    return f"{name}:{line}" if line else f"{name}"


def _resolve(value, spec: Field, label: str):
    if spec.many:
        if not isinstance(value, list):
            value = [value]
        return [_resolve(v, Field(spec.default, spec.unit, spec.kind, False,
                                  spec.choices), label) for v in value]
    if spec.unit is not None:
        return parse_quantity(value, spec.unit, label)
    if spec.kind is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ScenarioError(f"{label}: {value!r} is not an integer")
        return value
    if spec.kind is not None and not isinstance(value, spec.kind):
        raise ScenarioError(
            f"{label}: {value!r} is not a {spec.kind.__name__}"
        )
    if spec.choices and value not in spec.choices:
        raise ScenarioError(
            f"{label}: {value!r} is not allowed{_suggest(str(value), spec.choices)}"
        )
    return value


def resolve_values(data: dict, path=None, text: str = "") -> Scenario:
    """Check parsed TOML data against its kind's schema and resolve it.

    Raises
    ------
    ScenarioError
        For an unknown kind, section or key (with the nearest valid one), a
        missing required key, or a value of the wrong type or unit.
    """
    head = data.get("scenario")
    if not isinstance(head, dict) or "kind" not in head:
        raise ScenarioError(
            f"{path or '<scenario>'}: missing [scenario] section with a 'kind' key; "
            "allowed kinds: " + ", ".join(sorted(SCHEMAS))
        )
    kind = head["kind"]
    if kind not in SCHEMAS:
        raise ScenarioError(
            f"{_where(path, text, 'scenario', 'kind')}: unknown scenario kind "
            f"{kind!r}{_suggest(str(kind), sorted(SCHEMAS))}"
        )
    schema = SCHEMAS[kind]
    values: dict[str, dict[str, Any]] = {}
    for section in data:
        if section not in schema:
            raise ScenarioError(
                f"{_where(path, text, None, section)}: unknown section "
                f"[{section}] for kind {kind!r}{_suggest(section, schema)}"
            )
        if not isinstance(data[section], dict):
            raise ScenarioError(
                f"{_where(path, text, None, section)}: {section!r} must be a "
                "[section] of keys"
            )
    for section, fields_ in schema.items():
        given = data.get(section, {})
        for key in given:
            if key not in fields_:
                raise ScenarioError(
                    f"{_where(path, text, section, key)}: unknown key {key!r} in "
                    f"[{section}]{_suggest(key, fields_)}"
                )
        resolved = {}
        for key, spec in fields_.items():
            label = f"[{section}] {key}"
            if key in given:
                try:
                    resolved[key] = _resolve(given[key], spec, label)
                except (UnitError, ScenarioError) as error:
                    raise ScenarioError(
                        f"{_where(path, text, section, key)}: {error}"
                    ) from None
            elif spec.default is REQUIRED:
                raise ScenarioError(
                    f"{path or '<scenario>'}: [{section}] needs the key {key!r} "
                    f"({spec.doc})"
                )
            else:
                resolved[key] = spec.default
        values[section] = resolved
    name = values["scenario"]["name"]
    if not re.fullmatch(r"[A-Za-z0-9_.-]+", name):
        raise ScenarioError(
            f"{_where(path, text, 'scenario', 'name')}: name {name!r} may only "
            "hold letters, digits, '_', '-' and '.' (it names a results folder)"
        )
    return Scenario(name, kind, Path(path) if path else None, values, text)


def load_scenario(path: str | Path) -> Scenario:
    """Read, check and resolve a scenario file.

    Parameters
    ----------
    path : str or pathlib.Path
        TOML scenario file.

    Raises
    ------
    ScenarioError
        If the file is missing, malformed (the message names the line) or
        does not fit its kind's schema.
    """
    # The kinds register their schemas on import.
    from . import kinds  # noqa: F401

    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ScenarioError(f"{path}: no such scenario file") from None
    except (OSError, UnicodeDecodeError) as error:
        raise ScenarioError(f"{path}: cannot read: {error}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ScenarioError(f"{path}: malformed TOML: {error}") from None
    return resolve_values(data, path, text)
