"""Markdown reports from Jinja2 templates: the prose in a template file, the numbers in a context of plain data.

`render` fills ``<folder>/<name>`` with a context (dicts, dataclasses, numbers, strings) and returns
the text. Undefined names fail (`jinja2.StrictUndefined`) instead of printing nothing; a block tag
on a line of its own leaves no blank line (``trim_blocks``, ``lstrip_blocks``); the file's last
newline is kept. The two number formats every report uses are filters: ``num`` (Python's format
spec, ``"g"`` by default) and ``sig3`` (`three_significant`); ``x is finite`` tests a number.

Examples
--------
>>> import tempfile, pathlib
>>> folder = pathlib.Path(tempfile.mkdtemp())
>>> _ = (folder / "t.md.j2").write_text("# {{ title }}\\n{% for x in xs %}\\n* {{ x | sig3(' m') }}\\n{% endfor %}\\n")
>>> print(render(folder, "t.md.j2", {"title": "Runs", "xs": [0.123456, float("inf")]}), end="")
# Runs
* 0.123 m
* never
"""
import functools
import math

import jinja2


def three_significant(x, unit=""):
    """Three significant digits with an optional unit suffix; ``n/a`` for None or nan, ``never`` for inf.

    Examples
    --------
    >>> three_significant(0.0016934, " m"), three_significant(0), three_significant(None)
    ('0.00169 m', '0', 'n/a')
    """
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "n/a"
    if math.isinf(x):
        return "never"
    if x == 0:
        return "0"
    return f"{x:.3g}{unit}"


@functools.cache
def _environment(folder):
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(folder), undefined=jinja2.StrictUndefined,
                             trim_blocks=True, lstrip_blocks=True, keep_trailing_newline=True, autoescape=False)
    env.filters["num"] = lambda x, spec="g": format(x, spec)
    env.filters["sig3"] = three_significant
    env.tests["finite"] = math.isfinite
    return env


def render(folder, name, context):
    """The template ``folder/name`` filled with ``context`` (a mapping of plain data)."""
    return _environment(str(folder)).get_template(name).render(**context)
