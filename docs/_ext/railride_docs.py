"""Sphinx extension of the railride documentation: pages generated from the code.

Directives (each reads railride's own tables at build time, so the pages
cannot drift from what the code accepts):

``.. railride-scenario-kinds::``
    One table of :data:`railride.scenarios.config.kinds.KINDS`: the kinds,
    what they do, their sections and the shipped scenarios of each kind.
``.. railride-scenario-sections::``
    One titled section per scenario file section, with a table of its keys
    (type and unit, default, allowed values, meaning), from the
    ``{section: {key: Field}}`` schemas of the kinds.
``.. railride-parameter-sets::``
    The named coach and mix element parameter sets, value, unit, source.
``.. railride-toplevel-api::``
    The names ``import railride`` gives (``railride._LOCATIONS``), grouped as
    in ``src/railride/__init__.py``, as autosummary tables that link to the
    place each is documented.
``.. railride-command-help::``
    ``railride --help`` and the help of every sub-command, from the parser.
``.. railride-references::``
    The papers and standards of :data:`railride.references.REFERENCES`.
``.. railride-shipped-scenario:: NAME``
    A scenario file shipped with the package, as installed.

Cross-references: ``railride.coach`` and the other lazily loaded names, and
names re-exported by a package (``railride.suspension.run_rig``), resolve
to where the object is documented; a short name in a docstring resolves to
the one documented object of that name. In the hand-written pages (user
guide, gallery, the top-level API page) an unresolved Python reference is an
error; docstrings are not held to that (``nitpicky`` is off).

Docstrings are plain text first (``help()``): ``|x|`` (an absolute value) is
escaped rather than read as a substitution, and a citation ``[1]_`` of the
module's References becomes "[1]" where the object's own docstring has none.

autosummary looks a dotted name up as an attribute first, so a submodule
named like a function its package re-exports would be documented as that
function; the importer is wrapped to prefer the submodule.
"""

from __future__ import annotations

import ast
import builtins
import importlib
import importlib.util
import inspect
import io
import os
import pkgutil
import re
from contextlib import redirect_stdout
from pathlib import Path

from docutils import nodes
from docutils.statemachine import StringList
from sphinx.util import logging
from sphinx.util.docutils import SphinxDirective
from sphinx.util.nodes import make_refnode, nested_parse_with_titles

logger = logging.getLogger(__name__)

#: Documents whose Python cross-references must all resolve.
STRICT_DOCS = re.compile(r"^(index|guide/|auto_examples/|api/railride$)")
#: Packages the documentation does not link to (no intersphinx: offline build).
EXTERNAL = {"numpy", "scipy", "matplotlib", "pandas", "exudyn", "dask"}


# -- helpers -------------------------------------------------------------------

_RST_SPECIAL = re.compile(r"([\\*`_|\[\]<>])")


def esc(text: str) -> str:
    """Text as it must be written in reST to come out unchanged.

    A leading "M. " (an initial) would start an enumerated list.
    """
    text = _RST_SPECIAL.sub(r"\\\1", str(text))
    return re.sub(r"^([A-Za-z0-9]{1,3})\.(\s)", r"\1\\.\2", text)


def lit(text: str) -> str:
    """An inline literal (``text``), safe for any text without backquotes."""
    text = str(text)
    if not text.strip():
        return "(empty)"
    if "`" in text:
        return esc(text)
    return f":code:`{text}`" if text != text.strip() else f"``{text}``"


def fmt_number(value: float) -> str:
    """A number with six significant digits."""
    return f"{value:.6g}"


def fmt_default(field) -> str:
    """The default of a schema Field, as a reader wants it."""
    from railride.scenarios.config.schema import REQUIRED

    value = field.default
    if value is REQUIRED:
        return "*required*"
    if value is None:
        return "*not set*"

    def one(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return f'"{v}"'
        if isinstance(v, float | int) and field.unit:
            text = f"{fmt_number(v)} {field.unit}"
            if field.unit == "m/s":
                text += f" ({fmt_number(v * 3.6)} km/h)"
            return text
        if isinstance(v, float):
            return fmt_number(v)
        return str(v)

    if isinstance(value, list | tuple):
        return lit("[" + ", ".join(one(v) for v in value) + "]")
    return lit(one(value))


def list_table(header: list[str], rows: list[list[str]], widths: str = "auto",
               cls: str = "") -> list[str]:
    """The lines of a list-table (cells are already reST)."""
    lines = [".. list-table::", "   :header-rows: 1", f"   :widths: {widths}"]
    if cls:
        lines.append(f"   :class: {cls}")
    lines.append("")
    for row in [header, *rows]:
        for i, cell in enumerate(row):
            bullet = "   * - " if i == 0 else "     - "
            cell_lines = str(cell).splitlines() or [""]
            lines.append(bullet + cell_lines[0])
            lines += ["       " + extra for extra in cell_lines[1:]]
    lines.append("")
    return lines


class _GeneratedDirective(SphinxDirective):
    """A directive whose content is reST generated by :meth:`lines`."""

    has_content = False

    def lines(self) -> list[str]:  # pragma: no cover - overridden
        """The reST the directive stands for."""
        raise NotImplementedError

    def run(self):
        """Parse :meth:`lines` in place of the directive, titles allowed."""
        container = nodes.container()
        source = self.get_source_info()[0] or self.env.docname
        text = StringList()
        for i, line in enumerate(self.lines()):
            text.append(line, f"{source} <{self.name}>", i)
        nested_parse_with_titles(self.state, text, container)
        return container.children


# -- the scenario file reference -------------------------------------------------

def _shipped_by_kind() -> dict[str, list[str]]:
    from importlib import resources

    from railride.scenarios.config.loader import load_scenario

    folder = resources.files("railride.scenarios")
    out: dict[str, list[str]] = {}
    for item in sorted(folder.iterdir(), key=lambda p: p.name):
        if item.name.endswith(".toml"):
            scenario = load_scenario(Path(str(item)))
            out.setdefault(scenario.kind, []).append(item.name)
    return out


def _section_groups():
    """[(section name, schema, [kinds])], one per distinct schema, file order."""
    from railride.scenarios.config.kinds import KINDS

    groups: list[tuple[str, dict, list[str]]] = []
    for kind in KINDS.values():
        for name, schema in kind.sections.items():
            for group in groups:
                if group[0] == name and group[1] is schema:
                    group[2].append(kind.name)
                    break
            else:
                groups.append((name, schema, [kind.name]))
    return groups


class ScenarioKinds(_GeneratedDirective):
    """The table of scenario kinds."""

    def lines(self):  # noqa: D102 - see the class
        from railride.scenarios.config.kinds import KINDS

        shipped = _shipped_by_kind()
        rows = []
        for kind in KINDS.values():
            sections = ", ".join(f":ref:`[{s}] <scenario-section-{s}>`"
                                 for s in kind.sections)
            files = ", ".join(lit(f) for f in shipped.get(kind.name, [])) or "--"
            rows.append([lit(kind.name), esc(kind.description[:1].upper()
                                            + kind.description[1:]) + ".",
                         sections, files])
        return list_table(["kind", "what it runs", "sections", "shipped example"],
                          rows, widths="12 40 30 18")


class ScenarioSections(_GeneratedDirective):
    """One section with a key table per scenario file section."""

    def lines(self):  # noqa: D102 - see the class
        from railride.scenarios.config import sections as module
        from railride.scenarios.config.kinds import KINDS

        # the comment of each schema in sections.py ("#: [track]: ...")
        comments = {}
        analyzer_docs = _attribute_docs(module)
        for attr, value in vars(module).items():
            if isinstance(value, dict) and attr in analyzer_docs:
                comments[id(value)] = analyzer_docs[attr]
        groups = _section_groups()
        names = [g[0] for g in groups]
        labelled: set[str] = set()
        out: list[str] = []
        for name, schema, kinds in groups:
            several = names.count(name) > 1
            title = f"[{name}]" + (f" ({', '.join(kinds)})" if several else "")
            label = f"scenario-section-{name}"
            if label in labelled:  # the same section name, another schema
                label += "-" + kinds[0]
            labelled.add(label)
            out += [f".. _{label}:", "", esc(title), "-" * (len(esc(title)) + 2), ""]
            comment = comments.get(id(schema), "")
            comment = re.sub(r"^\[[a-z]+\]:\s*", "", comment)
            if comment:
                out += [doc_text(comment[:1].upper() + comment[1:]), ""]
            if kinds != list(KINDS):
                out += ["Kinds " + ", ".join(lit(k) for k in kinds) + ".", ""]
            elif "every kind" not in comment:
                out += ["Every kind.", ""]
            rows = []
            for key, field in schema.items():
                choices = ", ".join(lit(c) for c in field.choices) or "--"
                rows.append([lit(key), esc(field.describe_type()),
                             fmt_default(field), choices, doc_text(field.doc)])
            out += list_table(["key", "type [unit]", "default", "allowed values",
                               "meaning"], rows, widths="18 18 18 18 28")
        return out


def doc_text(text: str) -> str:
    """A schema's one-line doc as reST: ````x```` and command-line options as
    literals, the rest escaped."""
    if not text:
        return "--"
    out = []
    for n, part in enumerate(re.split(r"``([^`]+)``", text)):
        if n % 2:  # inside ``...``
            out.append(lit(part))
            continue
        out += [lit(p) if p.startswith("--") else esc(p)
                for p in re.split(r"(--[a-z][a-z-]*)", part)]
    return "".join(out)


def _attribute_docs(module) -> dict[str, str]:
    """``#:`` comments of a module's top-level names, joined to one line."""
    from sphinx.pycode import ModuleAnalyzer

    docs = ModuleAnalyzer.for_module(module.__name__).find_attr_docs()
    return {name: " ".join(line.strip() for line in lines if line.strip())
            for (scope, name), lines in docs.items() if scope == ""}


class ParameterSets(_GeneratedDirective):
    """The named coach and mix element parameter sets."""

    def lines(self):  # noqa: D102 - see the class
        from railride.suspension import PARAMETER_SETS, PARAMETER_UNITS
        from railride.vehicle.parameters import COACH_SETS, COACH_SOURCES, COACH_UNITS

        out = []
        for name, params in COACH_SETS.items():
            out += [f"Coach set {lit(name)} (:data:`~railride.COACH_SETS`):", ""]
            rows = [[lit(key), f"{fmt_number(getattr(params, key))}",
                     esc(unit or "-"), esc(COACH_SOURCES.get(key, "--"))]
                    for key, unit in COACH_UNITS.items()]
            element = params.mix_element
            element_set = next((n for n, p in PARAMETER_SETS.items()
                                if p == element), "changed")
            rows.append([lit("mix_element"), lit(element_set), "--",
                         esc(COACH_SOURCES.get("mix_element", "--"))])
            out += list_table(["parameter", "value", "unit", "source"], rows,
                              widths="22 12 10 56")
        for name, params in PARAMETER_SETS.items():
            out += [f"Mix element set {lit(name)} "
                    "(:data:`~railride.suspension.parameters.PARAMETER_SETS`):", ""]
            rows = [[lit(key), fmt_number(getattr(params, key)), esc(unit)]
                    for key, unit in PARAMETER_UNITS.items()]
            out += list_table(["parameter", "value", "unit"], rows,
                              widths="30 30 40")
        return out


# -- the top-level API -------------------------------------------------------

def _groups_of_locations() -> list[tuple[str, list[str]]]:
    """The names of ``railride._LOCATIONS`` by the comments that group them."""
    source = Path(inspect.getsourcefile(railride_module())).read_text(encoding="utf-8")
    groups: list[tuple[str, list[str]]] = []
    inside = False
    for line in source.splitlines():
        stripped = line.strip()
        if stripped.startswith("_LOCATIONS = {"):
            inside = True
            continue
        if not inside:
            continue
        if stripped.startswith("}"):
            break
        if stripped.startswith("#"):
            groups.append((stripped.lstrip("# ").strip(), []))
            continue
        match = re.match(r'"([A-Za-z0-9_]+)"\s*:', stripped)
        if match:
            if not groups:
                groups.append(("", []))
            groups[-1][1].append(match.group(1))
    listed = {n for _, names in groups for n in names}
    missing = [n for n in railride_module()._LOCATIONS if n not in listed]
    if missing:
        groups.append(("other", missing))
    return groups


def railride_module():
    """The railride package (imported late: conf.py may set up paths first)."""
    return importlib.import_module("railride")


def _defines(module_name: str, name: str) -> bool:
    """True if the module's source assigns ``name`` at top level."""
    try:
        module = importlib.import_module(module_name)
        path = inspect.getsourcefile(module)
    except (ImportError, TypeError):
        return False
    if not path:
        return False
    tree = ast.parse(Path(path).read_text(encoding="utf-8"))
    for node in tree.body:
        targets = []
        if isinstance(node, ast.Assign):
            targets = node.targets
        elif isinstance(node, ast.AnnAssign):
            targets = [node.target]
        if any(isinstance(t, ast.Name) and t.id == name for t in targets):
            return True
    return False


def canonical_name(module_name: str, name: str) -> str | None:
    """Where the object ``module_name.name`` is documented, or None."""
    try:
        module = importlib.import_module(module_name)
        obj = getattr(module, name)
    except (ImportError, AttributeError):
        return None
    if inspect.ismodule(obj):
        return obj.__name__
    if inspect.isclass(obj) or inspect.isfunction(obj):
        return f"{obj.__module__}.{obj.__qualname__}"
    if _defines(module_name, name):
        return f"{module_name}.{name}"
    if hasattr(module, "__path__"):  # a package: which submodule defines it
        for info in pkgutil.walk_packages(module.__path__, module_name + "."):
            # never import a __main__ (it runs the command line)
            if not info.name.endswith("__main__") and _defines(info.name, name):
                return f"{info.name}.{name}"
    return None


class ToplevelAPI(_GeneratedDirective):
    """Autosummary tables of the names ``import railride`` gives."""

    def lines(self):  # noqa: D102 - see the class
        rr = railride_module()
        current = self.env.ref_context.get("py:module")
        out = []
        for title, names in _groups_of_locations():
            if title:
                out += [f".. rubric:: {esc(title[:1].upper() + title[1:])}", ""]
            out += [".. autosummary::", ""]
            for name in names:
                target = canonical_name(rr._LOCATIONS[name], name)
                if target is None:
                    logger.warning("railride_docs: cannot find where railride.%s "
                                   "is defined", name, location=self.get_location())
                    continue
                if current and target.startswith(current + "."):
                    target = target[len(current) + 1:]  # autosummary wants it so
                out.append(f"   ~{target}")
            out.append("")
        return out


# -- the command line ------------------------------------------------------------

class CommandHelp(_GeneratedDirective):
    """``railride --help`` and each sub-command's help."""

    def lines(self):  # noqa: D102 - see the class
        import argparse

        from railride.scenarios.cli import build_parser

        parser = build_parser()
        out = []
        sub = next(a for a in parser._actions
                   if isinstance(a, argparse._SubParsersAction))
        entries = [("railride", parser)] + [(f"railride {n}", p)
                                            for n, p in sub.choices.items()]
        for title, p in entries:
            out += [".. rubric:: " + lit(title), "", ".. code-block:: text", ""]
            buffer = io.StringIO()
            columns = os.environ.get("COLUMNS")
            os.environ["COLUMNS"] = "80"  # the same line breaks on every machine
            try:
                with redirect_stdout(buffer):
                    p.print_help()
            finally:
                if columns is None:
                    del os.environ["COLUMNS"]
                else:
                    os.environ["COLUMNS"] = columns
            out += ["   " + line for line in buffer.getvalue().splitlines()]
            out.append("")
        return out


# -- references ----------------------------------------------------------------

class References(_GeneratedDirective):
    """The cited sources."""

    def lines(self):  # noqa: D102 - see the class
        from railride.references import REFERENCES

        rows = [[lit(key), esc(ref.citation) + ". " + _doi_link(ref.locator),
                 esc(ref.used_for[:1].upper() + ref.used_for[1:]) + "."]
                for key, ref in REFERENCES.items()]
        return list_table(["key", "source", "used for"], rows, widths="14 52 34")


def _doi_link(locator: str) -> str:
    match = re.fullmatch(r"doi:(\S+)", locator)
    if match:
        return f"`{esc(locator)} <https://doi.org/{match.group(1)}>`__"
    return esc(locator) + "."


# -- shipped scenario files -------------------------------------------------------

class ShippedScenario(SphinxDirective):
    """A shipped scenario file, as installed with the package, as a TOML block."""

    required_arguments = 1
    has_content = False

    def run(self):
        """The file as a literal block."""
        from importlib import resources

        name = self.arguments[0]
        item = resources.files("railride.scenarios").joinpath(f"{name}.toml")
        text = item.read_text(encoding="utf-8")
        block = nodes.literal_block(text, text)
        block["language"] = "toml"
        return [block]


# -- docstrings --------------------------------------------------------------------

# |x| in plain-text formulas ("|d|", "|Wb|^2") is an absolute value, not a
# reST substitution.
_BARS = re.compile(r"(?<![\\|`])\|(?=[^\s|])([^|`\n]*?[^\s\\|])\|(?![|_])")
_CITATION = re.compile(r"\[(\d+)\]_")
_CITATION_TARGET = re.compile(r"^\s*\.\. \[(\d+)\]")


def plain_text_docstring(app, what, name, obj, options, lines):
    """Let plain-text docstrings render: |x| as bars, orphan [1]_ as [1].

    A citation ``[1]_`` whose ``.. [1]`` is in the module's docstring, not in
    the object's own, would be an unknown target: it becomes plain "[1]".
    Lines of doctests and literal blocks are left alone.
    """
    targets = {m.group(1) for line in lines if (m := _CITATION_TARGET.match(line))}
    literal_indent = None
    for i, line in enumerate(lines):
        stripped = line.strip()
        indent = len(line) - len(line.lstrip())
        if literal_indent is not None:
            if stripped and indent <= literal_indent:
                literal_indent = None
            else:
                continue
        if stripped.startswith((">>>", "...", "| ", "+-", "+=")):
            continue  # doctests, table rows and borders
        line = _CITATION.sub(lambda m: m.group(0) if m.group(1) in targets
                             else f"[{m.group(1)}]", line)
        line = _BARS.sub(lambda m: "\\|" + m.group(1) + "\\|", line)
        lines[i] = line
        if stripped.endswith("::"):
            literal_indent = indent


# -- cross-references ------------------------------------------------------------

def _candidates(target: str, node) -> list[str]:
    """Full names ``target`` may stand for, in the order tried."""
    rr = railride_module()
    names = []
    if target.startswith("railride.") and target.count(".") == 1:
        short = target.split(".", 1)[1]
        if short in rr._LOCATIONS:
            names.append(canonical_name(rr._LOCATIONS[short], short))
    prefixes = [""]
    module = node.get("py:module")
    if module:
        prefixes.append(module + ".")
        parent = module.rsplit(".", 1)[0]
        prefixes.append(parent + ".")
    for prefix in prefixes:
        full = prefix + target
        if not full.startswith("railride."):
            continue
        head, _, last = full.rpartition(".")
        names.append(canonical_name(head, last))
        # a method or attribute of a re-exported class: railride.Run.plot
        owner, _, cls = head.rpartition(".")
        if owner.startswith("railride"):
            base = canonical_name(owner, cls)
            if base:
                names.append(f"{base}.{last}")
    return [n for n in dict.fromkeys(names) if n and n != target]


def missing_reference(app, env, node, contnode):
    """Resolve re-exported names; refuse unresolved ones in the guide."""
    if node.get("refdomain") != "py":
        return None
    target = node.get("reftarget", "")
    domain = env.get_domain("py")
    for name in _candidates(target, node):
        resolved = domain.resolve_xref(env, node["refdoc"], app.builder,
                                       node["reftype"], name, node, contnode)
        if resolved is not None:
            return resolved
    # a short name in a docstring ("RigResult"): the one documented object
    # whose full name ends with it
    if target and not target.startswith("railride"):
        types = domain.objtypes_for_role(node["reftype"]) or None
        matches = domain.find_obj(env, None, None, target, None, 1)
        matches = [(n, o) for n, o in matches if n.startswith("railride.")
                   and (types is None or o.objtype in types)]
        if len(matches) == 1:
            name, entry = matches[0]
            return make_refnode(app.builder, node["refdoc"], entry.docname,
                                entry.node_id, contnode, name)
    head = target.lstrip("~.").split(".")[0]
    external = head in EXTERNAL or hasattr(builtins, head)
    if STRICT_DOCS.match(node.get("refdoc", "")) and not external:
        logger.warning("railride_docs: unresolved Python reference %r in a "
                       "hand-written page", target, location=node,
                       type="railride", subtype="reference")
    return None


# -- autosummary: a module named like a function its package re-exports -----------

def _prefer_modules(original):
    """Wrap autosummary's importer so a submodule wins over a package attribute.

    ``railride.vehicle.ride`` re-exports the function ``weighting`` of its
    submodule ``weighting``; autosummary looks the attribute up first and
    would document the function where the module's page belongs.
    """
    def import_by_name(name, grouped_exception=True):
        if name.startswith("railride.") and not name.endswith("__main__"):
            try:
                spec = importlib.util.find_spec(name)
            except (ImportError, AttributeError, ValueError):
                spec = None
            if spec is not None:
                return importlib.import_module(name), None, name
        return original(name, grouped_exception)

    import_by_name.wrapped = original
    return import_by_name


def setup(app):
    """Register the directives and the event handlers."""
    from sphinx.ext import autosummary

    if not hasattr(autosummary._import_by_name, "wrapped"):
        autosummary._import_by_name = _prefer_modules(autosummary._import_by_name)
    app.add_directive("railride-scenario-kinds", ScenarioKinds)
    app.add_directive("railride-scenario-sections", ScenarioSections)
    app.add_directive("railride-parameter-sets", ParameterSets)
    app.add_directive("railride-toplevel-api", ToplevelAPI)
    app.add_directive("railride-command-help", CommandHelp)
    app.add_directive("railride-references", References)
    app.add_directive("railride-shipped-scenario", ShippedScenario)
    app.connect("missing-reference", missing_reference, priority=900)
    # before numpydoc (priority 500), which renames the citations it finds
    app.connect("autodoc-process-docstring", plain_text_docstring, priority=400)
    return {"version": "1.0", "parallel_read_safe": True,
            "parallel_write_safe": True}

