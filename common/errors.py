"""Typed errors of the toolkit: bad input from the user is one line, never a traceback.

Examples
--------
>>> raise UserError("vehicle.track_width: must be > 0, got -1")
Traceback (most recent call last):
...
common.errors.UserError: vehicle.track_width: must be > 0, got -1
"""


class UserError(Exception):
    """Bad input from the user (a file, an option, a value): reported as ``error: <message>``."""
