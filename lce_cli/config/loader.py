"""Reading a case: YAML or dict, ``--set`` overrides, scene defaults, validation.

Everything that can go wrong on the way ends as one ``CaseError`` whose text names the file, the
key path, the value given and what is allowed, so the CLI never needs to show a traceback for a
mistake in a case file.
"""

from __future__ import annotations

import copy
import difflib
import re
import reprlib
import typing
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ValidationError

from lce_cli.config.defaults import SCENE_DEFAULTS, SCENE_ONLY_SECTIONS
from lce_cli.config.errors import CaseError
from lce_cli.config.schema import CASE_CLASSES, SCENES, Case

Overrides = Iterable[str] | Mapping[str, Any] | None


# YAML 1.1 (PyYAML) reads 1e-3 or 1e400 as strings: a float needs a dot and a signed exponent
# there. Case files are written by people who expect the YAML 1.2 / JSON reading, so every
# decimal with an exponent is a number (1e400 then becomes inf and is refused as not finite).
_YAML12_EXPONENT_FLOAT = re.compile(r"^[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)[eE][-+]?[0-9]+$")
# A case file is a few dozen keys; more aliases than this is an alias bomb (billion laughs),
# whose expansion would exhaust memory in whatever walks the data after parsing.
MAX_ALIASES = 100
MAX_CASE_BYTES = 1_000_000


class _UniqueKeyLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that rejects duplicate keys (PyYAML would silently collapse them),
    reads exponent floats the YAML 1.2 way and refuses alias bombs."""

    def __init__(self, stream: Any) -> None:
        super().__init__(stream)
        self._aliases = 0

    def compose_node(self, parent: Any, index: Any) -> Any:
        if self.check_event(yaml.AliasEvent):
            self._aliases += 1
            if self._aliases > MAX_ALIASES:
                event = self.peek_event()
                raise yaml.composer.ComposerError(
                    None, None, f"more than {MAX_ALIASES} aliases (*name): a case file does not "
                    "need them; is this a YAML alias bomb?", event.start_mark)
        return super().compose_node(parent, index)

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        seen: set[Any] = set()
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                continue
            key = self.construct_object(key_node, deep=deep)
            try:
                duplicate = key in seen
            except TypeError:  # an unhashable key (a list or mapping used as a key)
                raise yaml.constructor.ConstructorError(
                    None, None, f"a key must be a plain name, got {key!r}", key_node.start_mark
                ) from None
            if duplicate:
                raise yaml.constructor.ConstructorError(
                    None, None, f"duplicate key {key!r}", key_node.start_mark
                )
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


_UniqueKeyLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float", _YAML12_EXPONENT_FLOAT, list("-+0123456789.")
)


MAX_EXPANDED_VALUES = 100_000


def _expanded_size(data: Any, memo: dict[int, int]) -> int:
    """How many values ``data`` holds once its aliases are expanded (shared parts counted
    each time they appear, computed once each)."""
    key = id(data)
    if key in memo:
        return memo[key]
    if isinstance(data, Mapping):
        size = 1 + sum(_expanded_size(k, memo) + _expanded_size(v, memo)
                       for k, v in data.items())
    elif isinstance(data, (list, tuple)):
        size = 1 + sum(_expanded_size(item, memo) for item in data)
    else:
        size = 1
    memo[key] = size
    return size


def parse_yaml(text: str) -> Any:
    """``text`` as YAML data the way a case file is read (duplicate keys are errors, 1e-3 is a
    float). Raises ``yaml.YAMLError`` (also for data whose aliases expand beyond
    ``MAX_EXPANDED_VALUES`` values: every later step, even an error message, would walk the
    expansion), or ``RecursionError`` for absurdly deep nesting."""
    data = yaml.load(text, Loader=_UniqueKeyLoader)  # noqa: S506 - a SafeLoader subclass
    if isinstance(data, (Mapping, list)) and _expanded_size(data, {}) > MAX_EXPANDED_VALUES:
        raise yaml.YAMLError(f"the aliases (*name) expand to more than {MAX_EXPANDED_VALUES} "
                             "values: a case file is a few dozen; is this a YAML alias bomb?")
    return data


def show(value: Any) -> str:
    """A value as the user would recognise it in a message (strings quoted), kept short."""
    if isinstance(value, str):
        text = repr(value)
    elif isinstance(value, (bool, list, dict)) or value is None:
        try:
            text = yaml.safe_dump(value, default_flow_style=True, width=10_000)
            text = text.strip().removesuffix("...").strip()
        except (yaml.YAMLError, RecursionError):  # deep or odd data: a short form is enough
            text = reprlib.repr(value)
    else:
        text = reprlib.repr(value) if isinstance(value, int) else repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def suggest(word: Any, choices: Iterable[str]) -> str:
    """' did you mean 'x'?' for a near miss (case-insensitive), or ''."""
    if not isinstance(word, str):
        return ""
    by_lower = {choice.lower(): choice for choice in choices}
    matches = difflib.get_close_matches(word.lower(), list(by_lower), n=1, cutoff=0.6)
    return f" did you mean '{by_lower[matches[0]]}'?" if matches else ""


def deep_merge(base: Mapping[str, Any], update: Mapping[str, Any]) -> dict[str, Any]:
    """``update`` over ``base``: mappings merge key by key, anything else replaces."""
    merged = copy.deepcopy(dict(base))
    for key, value in update.items():
        if isinstance(value, Mapping) and isinstance(merged.get(key), Mapping):
            merged[key] = deep_merge(merged[key], value)
        else:
            merged[key] = copy.deepcopy(value)
    return merged


def _set_path(tree: dict[str, Any], keys: list[str], value: Any, origin: str) -> None:
    node = tree
    for depth, key in enumerate(keys[:-1]):
        child = node.setdefault(key, {})
        if not isinstance(child, dict):
            section = ".".join(keys[: depth + 1])
            raise CaseError(f"{origin}: {section} is a value ({show(child)}), not a section")
        node = child
    node[keys[-1]] = value


def parse_overrides(overrides: Overrides) -> dict[str, Any]:
    """``["lce.E=60kPa", "lce.director=[1,0,0]"]`` or ``{"lce.E": ...}`` as a nested dict.

    Values given as strings are parsed as YAML, so lists, numbers and booleans come out typed.
    """
    tree: dict[str, Any] = {}
    if overrides is None:
        return tree
    if isinstance(overrides, Mapping):
        items = [(str(key), value, f"override {key!r}") for key, value in overrides.items()]
    else:
        if isinstance(overrides, str):
            overrides = [overrides]
        items = []
        for text in overrides:
            key, separator, raw = str(text).partition("=")
            if not separator or not key.strip():
                raise CaseError(f"--set {text!r}: expected key.path=value (e.g. --set lce.E=60kPa)")
            try:
                value = parse_yaml(raw)
            except (yaml.YAMLError, RecursionError, ValueError):
                raise CaseError(
                    f"--set {text!r}: the value {raw!r} is not valid YAML", key=key.strip()
                ) from None
            items.append((key.strip(), value, f"--set {text!r}"))
    for key, value, origin in items:
        keys = key.split(".")
        if any(not part for part in keys):
            raise CaseError(f"{origin}: {key!r} is not a key path like lce.E")
        _set_path(tree, keys, value, origin)
    return tree


def _read_yaml(path: Path, label: str) -> Any:
    if not path.exists():
        raise CaseError(f"case file not found (looked for {path.resolve()})", file=label)
    if path.is_dir():
        raise CaseError("is a directory, expected a YAML case file", file=label)
    try:
        if path.stat().st_size > MAX_CASE_BYTES:
            raise CaseError(f"the file is larger than {MAX_CASE_BYTES // 1000} kB; a case file "
                            "is a few dozen keys (is this the right file?)", file=label)
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as error:
        raise CaseError(f"not a UTF-8 text file ({error.reason} at byte {error.start}); a case "
                        "file is YAML text", file=label) from None
    except OSError as error:
        raise CaseError(f"cannot read the case file: {error.strerror or error}",
                        file=label) from None
    try:
        return parse_yaml(text)
    except RecursionError:
        raise CaseError("YAML nesting too deep to be a case file", file=label) from None
    except ValueError as error:  # e.g. an integer of more than 4300 digits
        raise CaseError(f"a value cannot be read: {error}", file=label) from None
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        problem = (getattr(error, "problem", None) or str(error)).splitlines()[0]  # one line
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise CaseError(f"YAML syntax error{where}: {problem}", file=label) from None


def _section_model(case_class: type[BaseModel], path: tuple[Any, ...]) -> type[BaseModel] | None:
    """The pydantic model that validates the section at ``path`` (None if it is not a model).

    A mapping or list of sections (scene mesh's ``materials.beam``, ``walls[0]``) is walked
    through its key or index to the section's model.
    """
    model: type[BaseModel] = case_class
    annotation: Any = None  # set while inside a mapping or list of sections
    for part in path:
        if annotation is not None:  # part is the container's key or index
            annotation = _container_item(annotation)
        elif isinstance(part, str) and part in model.model_fields:
            annotation = model.model_fields[part].annotation
        else:
            return None
        if _container_item(annotation) is not None:
            continue
        candidates = typing.get_args(annotation) or (annotation,)
        models = [c for c in candidates if isinstance(c, type) and issubclass(c, BaseModel)]
        if not models:
            return None
        model, annotation = models[0], None
    return model if annotation is None else None


def _container_item(annotation: Any) -> Any:
    """The item type of ``dict[str, X]`` or ``list[X]`` (Annotated unwrapped), else None."""
    while typing.get_origin(annotation) is typing.Annotated:
        annotation = typing.get_args(annotation)[0]
    origin = typing.get_origin(annotation)
    if origin is dict:
        return typing.get_args(annotation)[1]
    if origin is list:
        return typing.get_args(annotation)[0]
    return None


def _dotted(loc: Iterable[Any]) -> str:
    text = ""
    for part in loc:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text


def _from_validation_error(error: ValidationError, case_class: type[Case], scene: str) -> CaseError:
    """The first pydantic error as a CaseError with the dotted key path and the allowed values."""
    first = error.errors(include_url=False)[0]
    loc = tuple(first["loc"])
    kind = first["type"]
    context = first.get("ctx") or {}
    given = first.get("input")
    if kind == "lce_value":
        if "key" in context:
            loc = (*loc, context["key"])
        return CaseError(str(context["message"]), key=_dotted(loc))
    if kind == "extra_forbidden" and loc[:1] == ("contact",) and scene == "mesh":
        return CaseError("not used by scene 'mesh': its rigid walls are the walls list, "
                         "walls: [{point, normal, penalty, surface}]; remove the contact section",
                         key=_dotted(loc))
    if kind == "extra_forbidden" and loc[:1] == ("contact",) and scene != "microvalve":
        return CaseError(f"not used by scene '{scene}': it has no walls (only the microvalve "
                         "has contact); remove the contact section", key=_dotted(loc))
    if kind == "extra_forbidden":
        parent = _section_model(case_class, loc[:-1])
        hidden = getattr(parent, "hidden_keys", ()) if parent else ()
        allowed = [key for key in parent.model_fields if key not in hidden] if parent else []
        where = f"in {_dotted(loc[:-1])}" if loc[:-1] else "at the top level"
        return CaseError(
            f"unknown key;{suggest(loc[-1], allowed)} allowed {where}: {', '.join(allowed)}",
            key=_dotted(loc),
        )
    if kind == "finite_number":
        return CaseError(f"{show(given)} is not a finite number (YAML reads .nan, .inf and "
                         "numbers beyond 1.8e308 such as 1e400 as NaN or infinity); give a "
                         "finite value", key=_dotted(loc))
    if kind == "missing" and scene == "mesh" and loc in (("geometry",), ("geometry", "mesh")):
        return CaseError("required key is missing; give the mesh file, e.g. geometry: "
                         "{mesh: valve.msh, unit: mm}", key=_dotted(loc))
    if kind == "missing":
        return CaseError("required key is missing", key=_dotted(loc))
    if kind == "literal_error":
        expected = str(context.get("expected", ""))
        choices = [choice.strip().strip("'") for choice in expected.replace(" or ", ",").split(",")]
        if loc == ("model",):
            reason = f"is not available for scene '{scene}'"
        else:
            reason = "is not allowed"
        return CaseError(
            f"{show(given)} {reason};{suggest(given, choices)} choose one of: {', '.join(choices)}",
            key=_dotted(loc),
        )
    if kind in {"model_type", "model_attributes_type", "dict_type"}:
        section = _section_model(case_class, loc)
        keys = f" with keys {', '.join(section.model_fields)}" if section else ""
        return CaseError(
            f"{show(given)} is not a section; expected a mapping{keys}", key=_dotted(loc)
        )
    message = first["msg"]
    message = message[:1].lower() + message[1:]
    return CaseError(f"{show(given)} is not valid: {message}", key=_dotted(loc))


def _check_scene(data: Mapping[str, Any]) -> str:
    if "scene" not in data or data["scene"] is None:
        raise CaseError(f"required key is missing; choose one of: {', '.join(SCENES)}", key="scene")
    scene = data["scene"]
    if scene not in SCENES:
        raise CaseError(
            f"{show(scene)} is not a scene;{suggest(scene, SCENES)} "
            f"choose one of: {', '.join(SCENES)}",
            key="scene",
        )
    for section, scenes in SCENE_ONLY_SECTIONS.items():
        if data.get(section) is not None and scene not in scenes:
            hint = MESH_SCENE_HINTS.get(section, "") if scene == "mesh" else ""
            raise CaseError(
                f"not used by scene '{scene}' (only by {', '.join(scenes)}){hint}; remove it",
                key=section,
            )
    return scene


# What scene mesh uses instead of the built-in scenes' sections
MESH_SCENE_HINTS = {
    "film": ": films on tagged surfaces are films: {surface: {thickness, E, nu}}",
    "substrate": ": the mesh's volume regions are the solids (materials: {region: ...})",
    "clamp": ": clamps are boundary conditions, boundaries: {surface: clamp}",
}


def load_case(source: str | Path | Mapping[str, Any], overrides: Overrides = None) -> Case:
    """Read and validate a case: a YAML file path or a dict, then ``overrides``, over the scene's
    defaults. Returns the scene's ``Case`` subclass; raises ``CaseError`` for any problem.
    """
    label: str | None = None
    if isinstance(source, Mapping):
        data: Any = copy.deepcopy(dict(source))
    elif isinstance(source, (str, Path)):
        label = str(source)
        data = _read_yaml(Path(source), label)
        if data is None:
            raise CaseError("the case file is empty; start from `lce init SCENE`", file=label)
    else:
        raise CaseError(f"a case is a YAML file path or a mapping, got {type(source).__name__}")
    if not isinstance(data, Mapping):
        raise CaseError(
            "the case must be a mapping of keys (scene, lce, temperature, ...), "
            f"got {type(data).__name__} {show(data)}",
            file=label,
        )
    user = deep_merge(data, parse_overrides(overrides))
    # relative file names in a case (scene mesh's geometry.mesh) are relative to its folder
    case_dir = Path(label).resolve().parent if label is not None else Path.cwd()
    try:
        scene = _check_scene(user)
        case_class = CASE_CLASSES[scene]
        try:
            case = case_class.model_validate(deep_merge(SCENE_DEFAULTS[scene], user),
                                             context={"case_dir": case_dir})
        except ValidationError as error:
            raise _from_validation_error(error, case_class, scene) from None
        from lce_cli.config.consistency import case_warnings
        from lce_cli.config.resources import check_resources

        if scene == "mesh":  # the regions, model and data the case names must be in the mesh
            from lce_cli.config.mesh_checks import check_mesh_case

            check_mesh_case(case)
        warnings = case_warnings(user, case) + check_resources(case)
    except CaseError as error:
        raise error.with_file(label) from None
    case._source = Path(source) if label is not None else None
    case._warnings = warnings
    return case
