"""The one number validator of the toolkit: file fields and command-line options alike.

`number` checks one value read from a file (TOML, JSON) and `option` makes an ``argparse``
type from the same rules, so a bad value is refused before any expensive work with one line
that names the field and says what was expected.

Examples
--------
>>> from common.validate import number
>>> number(2, "vehicle.track_width", low=0, low_open=True)
2.0
>>> number(-1, "vehicle.track_width", low=0, low_open=True)
Traceback (most recent call last):
...
common.errors.UserError: vehicle.track_width: must be > 0, got -1
"""
import argparse
import math

from .errors import UserError


def _bound_text(low, high, low_open, high_open):
    parts = []
    if low is not None:
        parts.append(f"{'>' if low_open else '>='} {low:g}")
    if high is not None:
        parts.append(f"{'<' if high_open else '<='} {high:g}")
    return " and ".join(parts)


def problem(value, *, low=None, high=None, low_open=False, high_open=False, finite=True, integer=False,
            nonzero=False):
    """What is wrong with ``value`` as a number under these rules (a phrase), or None."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return f"expected {'an integer' if integer else 'a number'}, got {value!r}"
    if integer and not isinstance(value, int):
        return f"expected an integer, got {value!r}"
    if math.isnan(value) or (finite and math.isinf(value)):
        return f"must be finite, got {value!r}"
    too_low = low is not None and (value <= low if low_open else value < low)
    too_high = high is not None and (value >= high if high_open else value > high)
    if too_low or too_high:
        return f"must be {_bound_text(low, high, low_open, high_open)}, got {value!r}"
    if nonzero and value == 0:
        return "must not be 0"
    return None


def number(value, where, **rules):
    """``value`` as a float (int when ``integer=True``) or `UserError` ``<where>: <problem>``.

    Parameters
    ----------
    value : object
        What the file or caller gave.
    where : str
        The field's name as the user knows it (``file: table.key`` or ``--option``).
    **rules
        ``low``, ``high`` (bounds), ``low_open``, ``high_open`` (strict bounds), ``finite``
        (default True: refuse +-inf), ``integer``, ``nonzero``.
    """
    what = problem(value, **rules)
    if what is not None:
        raise UserError(f"{where}: {what}")
    return int(value) if rules.get("integer") else float(value)


def table_number(table, key, where, default=None, **rules):
    """``table[key]`` checked by `number`; ``default`` when absent (`UserError` if no default)."""
    name = f"{where}.{key}" if where else key
    if key not in table:
        if default is None:
            raise UserError(f"{name}: missing")
        return default
    return number(table[key], name, **rules)


def option(**rules):
    """An ``argparse`` ``type=`` that parses a number and applies `number`'s rules.

    Examples
    --------
    >>> import argparse
    >>> p = argparse.ArgumentParser()
    >>> _ = p.add_argument("--seed", type=option(integer=True, low=0), default=0)
    >>> p.parse_args(["--seed", "3"]).seed
    3
    """
    integer = rules.get("integer", False)

    def parse(text):
        try:
            value = int(text) if integer else float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"expected {'an integer' if integer else 'a number'}, got {text!r}") from None
        what = problem(value, **rules)
        if what is not None:
            raise argparse.ArgumentTypeError(what)
        return value

    parse.__name__ = "integer" if integer else "number"
    return parse
