"""File schemas: pydantic models that reject unknown keys, carry their bounds and document themselves.

Every file format of the toolkit (scenario, gains, requirements, campaign) is a tree of
`Schema` models. `parse` turns the first validation problem into one `UserError` line in the
toolkit's words (``vehicle.track_width: must be > 0, got -1``), and `field_table` writes the
Markdown reference of a model from the same field definitions, so the docs cannot drift from
what the loader accepts.

Examples
--------
>>> from pydantic import Field
>>> class Vehicle(Schema):
...     track_width: float = Field(1.0, gt=0, description="geometric track b_w (m)")
>>> parse(Vehicle, {"track_width": 0.55}).track_width
0.55
>>> parse(Vehicle, {"track_width": -1}, "my.toml: vehicle")
Traceback (most recent call last):
...
common.errors.UserError: my.toml: vehicle.track_width: must be > 0, got -1
>>> parse(Vehicle, {"trackwidth": 1}, "vehicle")
Traceback (most recent call last):
...
common.errors.UserError: vehicle.trackwidth: unknown key (expected one of: track_width)
"""
import math
import re
import types
import typing
from typing import Annotated

from pydantic import AllowInfNan, BaseModel, BeforeValidator, ConfigDict, Strict, ValidationError

from .errors import UserError

Number = Annotated[float, Strict()]
"""A finite number as a file writes it: an integer or a float, never a string or a boolean."""
Integer = Annotated[int, Strict()]
"""An integer as a file writes it (``3``, not ``3.0`` or ``"3"``)."""
Flag = Annotated[bool, Strict()]
"""``true`` or ``false``."""
Text = Annotated[str, Strict()]
"""A string."""


def _inf_text(value):
    if value == "inf":
        return math.inf
    if isinstance(value, float) and math.isnan(value):
        raise ValueError("must not be nan")
    return value


Limit = Annotated[float, Strict(), AllowInfNan(True), BeforeValidator(_inf_text)]
"""A number or ``inf`` (TOML's ``inf`` or the string ``"inf"``): a limit that may be absent."""


class Schema(BaseModel):
    """Base of every file model: unknown keys refused, finite numbers only, immutable."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, validate_default=True,
                              strict=False, use_attribute_docstrings=False)

    def replaced(self, **changes):
        """A validated copy with ``changes`` applied (`UserError` if they break a bound)."""
        return parse(type(self), {**self.model_dump(), **changes}, type(self).__name__)


class Record(Schema):
    """A `Schema` that is also the runtime value: it may be built with positional arguments in
    field order, as the dataclass it replaces was (``Ground(10.0)``).

    Examples
    --------
    >>> from pydantic import Field
    >>> class Ground(Record):
    ...     slope_deg: Number = Field(0.0, ge=-60, le=60, description="tilt (deg)")
    ...     friction: Number = Field(0.8, gt=0, description="Coulomb friction (-)")
    >>> Ground(10.0, friction=0.5)
    Ground(slope_deg=10.0, friction=0.5)
    """

    def __init__(self, *args, **kwargs):
        if args:
            names = [n for n in type(self).model_fields if n not in type(self).keyword_only]
            if len(args) > len(names):
                raise TypeError(f"{type(self).__name__} takes at most {len(names)} positional arguments")
            kwargs.update(zip(names, args))
        super().__init__(**kwargs)

    keyword_only: typing.ClassVar[tuple] = ()
    """Fields that are not taken positionally (e.g. a ``kind`` tag)."""


def bound_problems(record):
    """``name=value must be > 0``-style phrases for every field of ``record`` outside its bounds or
    not finite (a record built with ``model_construct``, as the C contract's error paths are tested).

    Examples
    --------
    >>> from pydantic import Field
    >>> class Rate(Record):
    ...     hz: Number = Field(100.0, gt=0, description="rate (Hz)")
    >>> bound_problems(Rate.model_construct(hz=-1.0))
    ['hz=-1 must be > 0']
    """
    out = []
    for name, field in type(record).model_fields.items():
        value = getattr(record, name)
        if not isinstance(value, (int, float)) or isinstance(value, bool):
            continue
        if not math.isfinite(value):
            out.append(f"{name}={value} is not finite")
            continue
        for m in field.metadata:
            for attr, sym, ok in (("gt", ">", value.__gt__), ("ge", ">=", value.__ge__),
                                  ("lt", "<", value.__lt__), ("le", "<=", value.__le__)):
                bound = getattr(m, attr, None)
                if bound is not None and not ok(bound):
                    out.append(f"{name}={value:g} must be {sym} {bound:g}")
    return out


_PHRASES = {
    "greater_than": lambda c: f"must be > {c['gt']:g}",
    "greater_than_equal": lambda c: f"must be >= {c['ge']:g}",
    "less_than": lambda c: f"must be < {c['lt']:g}",
    "less_than_equal": lambda c: f"must be <= {c['le']:g}",
    "finite_number": lambda c: "must be finite",
    "missing": lambda c: "missing",
    "float_type": lambda c: "expected a number",
    "float_parsing": lambda c: "expected a number",
    "int_type": lambda c: "expected an integer",
    "int_parsing": lambda c: "expected an integer",
    "int_from_float": lambda c: "expected an integer",
    "bool_type": lambda c: "expected true or false",
    "bool_parsing": lambda c: "expected true or false",
    "string_type": lambda c: "expected a string",
    "dict_type": lambda c: "expected a table",
    "model_type": lambda c: "expected a table",
    "model_attributes_type": lambda c: "expected a table",
    "list_type": lambda c: "expected a list",
    "literal_error": lambda c: f"expected {c['expected']}",
    "enum": lambda c: f"expected {c['expected']}",
    "too_short": lambda c: f"expected at least {c['min_length']} items",
    "too_long": lambda c: f"expected at most {c['max_length']} items",
}


def _path(loc, model=None):
    """``field.sub[2].key`` from a pydantic location, without the tags of discriminated unions."""
    path, candidates = "", [model] if model is not None else []
    for part in loc:
        if isinstance(part, int):
            path += f"[{part}]"
            continue
        if "[" in part or part.startswith("function-"):
            continue
        owner = next((m for m in candidates if part in m.model_fields), None)
        if owner is None:
            tagged = [m for m in candidates if _tag_of(m) == part]
            if tagged:  # the tag pydantic puts in the location of a discriminated union's member
                candidates = tagged
                continue
            path += f".{part}" if path else part
            candidates = []
            continue
        path += f".{part}" if path else part
        candidates = _models_of(owner.model_fields[part].annotation)
    return path


def _tag_of(model):
    """The value of a model's one-valued ``Literal`` field (its tag in a discriminated union), or None."""
    for f in model.model_fields.values():
        args = typing.get_args(f.annotation) if typing.get_origin(f.annotation) is typing.Literal else ()
        if len(args) == 1:
            return args[0]
    return None


def _where(prefix, loc, model=None):
    """``prefix.field.sub`` (``file.toml: field.sub`` when the prefix ends with a colon)."""
    path = _path(loc, model)
    if not prefix or not path:
        return prefix.rstrip(":") or path
    return f"{prefix} {path}" if prefix.endswith(":") else f"{prefix}.{path}"


def _candidates(model, loc):
    """The models a value at ``loc`` may be (nested models, list items and union tags followed)."""
    candidates = [model]
    for part in loc:
        if isinstance(part, int):
            continue
        owner = next((m for m in candidates if part in m.model_fields), None)
        if owner is not None:
            candidates = _models_of(owner.model_fields[part].annotation)
        else:
            candidates = [m for m in candidates if _tag_of(m) == part]
        if not candidates:
            return []
    return candidates


def _expected_keys(model, loc):
    """The field names allowed beside the unknown key at ``loc``."""
    candidates = _candidates(model, loc[:-1])
    return sorted(candidates[0].model_fields) if len(candidates) == 1 else None


def _models_of(annotation):
    """Every Schema subclass inside an annotation (``X``, ``X | None``, ``list[X]``, ``A | B``)."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    return [m for arg in typing.get_args(annotation) for m in _models_of(arg)]


def _model_of(annotation):
    """The first Schema subclass inside an annotation (``X``, ``X | None``, ``Optional[X]``), or None."""
    found = _models_of(annotation)
    return found[0] if found else None


def message(error, prefix="", model=None):
    """One line for one pydantic error dict: ``<prefix>.<field>: <what is wrong>, got <value>``."""
    kind, ctx, loc = error["type"], error.get("ctx") or {}, tuple(error["loc"])
    where = _where(prefix, loc, model)
    if kind in ("union_tag_invalid", "union_tag_not_found"):
        key = ctx.get("discriminator", "kind").strip("'")
        tags = ", ".join(str(_tag_of(m)) for m in _candidates(model, loc)) if model is not None else ""
        tags = tags or ctx.get("expected_tags", "").replace("'", "")
        if kind == "union_tag_not_found":
            return f"{where}.{key}: missing" + (f" (one of {tags})" if tags else "")
        return f"{where}.{key}: unknown {key} {ctx.get('tag')!r}; choose one of {tags}"
    if kind == "extra_forbidden":
        keys = _expected_keys(model, loc) if model is not None else None
        hint = f" (expected one of: {', '.join(keys)})" if keys else ""
        return f"{where}: unknown key{hint}"
    if kind == "missing":
        return f"{where}: missing"
    if kind == "literal_error":
        name = next((p for p in reversed(loc) if isinstance(p, str)), "value")
        expected = ctx.get("expected", "").replace("'", "")
        return f"{where}: unknown {name} {error.get('input')!r}; choose one of {expected}"
    phrase = _PHRASES.get(kind)
    if phrase is not None:
        try:
            text = phrase(ctx)
        except (KeyError, TypeError, ValueError):
            text = error["msg"]
    elif kind in ("value_error", "assertion_error"):
        text = str(ctx.get("error", error["msg"])).removeprefix("Value error, ")
        named = re.match(r"([A-Za-z_][\w.]*): (.*)", text)
        if named and model is not None and any(named[1].split(".")[0] in m.model_fields
                                               for m in _candidates(model, loc)):
            # a model's check that names one of its fields: report it at that field
            where, text = _where(prefix, loc + tuple(named[1].split(".")), model), named[2]
    else:
        text = error["msg"][0].lower() + error["msg"][1:]
    value = error.get("input")
    if kind in ("finite_number",) and isinstance(value, float) and math.isnan(value):
        text = "must be finite"
    shown = "" if isinstance(value, (dict, BaseModel)) or value is None else f", got {value!r}"
    return f"{where}: {text}{shown}" if where else f"{text}{shown}"


def parse(model, data, where=""):
    """``model`` validated from ``data`` (a dict); `UserError` with the first problem in one line.

    Parameters
    ----------
    model : type[Schema]
    data : dict
        As read from TOML or JSON.
    where : str
        What the user calls this table: ``"x.toml: vehicle"`` gives ``x.toml: vehicle.track_width: ...``,
        ``"x.toml:"`` gives ``x.toml: vehicle.track_width: ...`` for the whole file's model.
    """
    if not isinstance(data, dict):
        raise UserError(f"{where or model.__name__}: expected a table, got {type(data).__name__}")
    try:
        return model.model_validate(data)
    except ValidationError as err:
        errors = err.errors(include_url=False)
        # A typo gives an unknown key and a missing one: the unknown key says what to fix.
        first = next((e for e in errors if e["type"] == "extra_forbidden"), errors[0])
        raise UserError(message(first, where, model)) from None


# ---------------------------------------------------------------------------------------------
# Field reference, generated from the models


def _type_name(annotation):
    origin = typing.get_origin(annotation)
    if origin is Annotated:
        return _type_name(typing.get_args(annotation)[0])
    if origin is typing.Literal:
        return " \\| ".join(f"`{a!r}`".replace("'", '"') for a in typing.get_args(annotation))
    if origin in (typing.Union, types.UnionType):
        return " or ".join(_type_name(a) for a in typing.get_args(annotation) if a is not type(None))
    if origin in (list, tuple):
        args = [a for a in typing.get_args(annotation) if a is not Ellipsis]
        return f"list of {_type_name(args[0])}" if args else "list"
    if origin is dict:
        return "table"
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return f"table `{annotation.__name__}`"
    names = {float: "number", int: "integer", bool: "boolean", str: "string", dict: "table"}
    return names.get(annotation, str(annotation))


def _bounds(field):
    out = []
    for m in field.metadata:
        for attr, sym in (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<=")):
            value = getattr(m, attr, None)
            if value is not None:
                out.append(f"{sym} {value:g}")
    return ", ".join(out)


def _default(field):
    if field.is_required():
        return "required"
    value = field.get_default(call_default_factory=True)
    if isinstance(value, BaseModel):
        return "(table)"
    if isinstance(value, float) and math.isinf(value):
        return "inf" if value > 0 else "-inf"
    if value is None:
        return "none"
    if isinstance(value, bool):
        return f"`{str(value).lower()}`"
    if isinstance(value, tuple):
        value = list(value)
    return f"`{value!r}`".replace("'", '"')


def field_table(model, title=None, level=2, seen=None):
    """Markdown reference of ``model`` and the tables nested in it (one table per model).

    Returns
    -------
    list of str
        Lines: a heading per model, its docstring's first paragraph, and a table of
        key, type, default, bounds and description.
    """
    seen = set() if seen is None else seen
    if model in seen:
        return []
    seen.add(model)
    doc = " ".join((model.__doc__ or "").strip().split("\n\n")[0].split())
    lines = [f"{'#' * level} {title or model.__name__}", "", doc, "", "| key | type | default | bounds | meaning |",
             "|---|---|---|---|---|"]
    nested = []
    for name, field in model.model_fields.items():
        key = field.alias or name
        desc = (field.description or "").replace("|", "\\|").replace("\n", " ")
        lines.append(f"| `{key}` | {_type_name(field.annotation)} | {_default(field)} | {_bounds(field)} | {desc} |")
        nested += [(key, sub) for sub in _models_of(field.annotation)]
    lines.append("")
    for key, sub in nested:
        lines += field_table(sub, f"`{key}`: {sub.__name__}", level + 1, seen)
    return lines
