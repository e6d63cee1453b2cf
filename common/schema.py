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
import types
import typing

from pydantic import BaseModel, ConfigDict, ValidationError

from .errors import UserError


class Schema(BaseModel):
    """Base of every file model: unknown keys refused, finite numbers only, immutable."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, validate_default=True,
                              strict=False, use_attribute_docstrings=False)

    def replaced(self, **changes):
        """A validated copy with ``changes`` applied (`UserError` if they break a bound)."""
        return parse(type(self), {**self.model_dump(), **changes}, type(self).__name__)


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


def _where(prefix, loc):
    """``prefix.field.sub`` (``file.toml: field.sub`` when the prefix ends with a colon)."""
    parts = [str(p) for p in loc if not (isinstance(p, str) and ("[" in p or p.startswith("function-")))]
    path = ".".join(parts)
    if not prefix or not path:
        return prefix.rstrip(":") or path
    return f"{prefix} {path}" if prefix.endswith(":") else f"{prefix}.{path}"


def _expected_keys(model, loc):
    """The field names allowed beside the unknown key at ``loc`` (nested models followed)."""
    for part in loc[:-1]:
        field = model.model_fields.get(part) if isinstance(part, str) else None
        sub = _model_of(field.annotation) if field is not None else None
        if sub is None:
            return None
        model = sub
    return sorted(model.model_fields)


def _model_of(annotation):
    """The Schema subclass inside an annotation (``X``, ``X | None``, ``Optional[X]``), or None."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in typing.get_args(annotation):
        found = _model_of(arg)
        if found is not None:
            return found
    return None


def message(error, prefix="", model=None):
    """One line for one pydantic error dict: ``<prefix>.<field>: <what is wrong>, got <value>``."""
    kind, ctx, loc = error["type"], error.get("ctx") or {}, tuple(error["loc"])
    where = _where(prefix, loc)
    if kind == "extra_forbidden":
        keys = _expected_keys(model, loc) if model is not None else None
        hint = f" (expected one of: {', '.join(keys)})" if keys else ""
        return f"{where}: unknown key{hint}"
    if kind == "missing":
        return f"{where}: missing"
    phrase = _PHRASES.get(kind)
    if phrase is not None:
        try:
            text = phrase(ctx)
        except (KeyError, TypeError, ValueError):
            text = error["msg"]
    elif kind in ("value_error", "assertion_error"):
        text = str(ctx.get("error", error["msg"])).removeprefix("Value error, ")
    else:
        text = error["msg"][0].lower() + error["msg"][1:]
    value = error.get("input")
    if kind in ("finite_number",) and isinstance(value, float) and math.isnan(value):
        text = "must be finite"
    shown = "" if isinstance(value, (dict, BaseModel)) or value is None else f", got {value!r}"
    return f"{where}: {text}{shown}"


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
        raise UserError(message(err.errors(include_url=False)[0], where, model)) from None


# ---------------------------------------------------------------------------------------------
# Field reference, generated from the models


def _type_name(annotation):
    origin = typing.get_origin(annotation)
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
    return {float: "number", int: "integer", bool: "boolean", str: "string"}.get(annotation, str(annotation))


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
    return f"`{value!r}`".replace("'", '"') if value is not None else "none"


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
    doc = (model.__doc__ or "").strip().split("\n\n")[0].replace("\n", " ")
    lines = [f"{'#' * level} {title or model.__name__}", "", doc, "", "| key | type | default | bounds | meaning |",
             "|---|---|---|---|---|"]
    nested = []
    for name, field in model.model_fields.items():
        key = field.alias or name
        desc = (field.description or "").replace("|", "\\|").replace("\n", " ")
        lines.append(f"| `{key}` | {_type_name(field.annotation)} | {_default(field)} | {_bounds(field)} | {desc} |")
        sub = _model_of(field.annotation)
        if sub is not None:
            nested.append((key, sub))
    lines.append("")
    for key, sub in nested:
        lines += field_table(sub, f"`{key}`: {sub.__name__}", level + 1, seen)
    return lines
