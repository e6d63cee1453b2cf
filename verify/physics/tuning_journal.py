"""The physics tuning stage's journal: every finished run's requirement values, keyed by what it ran.

A run's key hashes the scenario text (the estimator settings a candidate sets included), the gains and the
requirement labels, so ``--resume`` finds a run again only when all three are the same.
"""
import hashlib
import json
import math
import time
from pathlib import Path

from common.errors import UserError
from common.files import read_json, write_atomic

JOURNAL_VERSION = 1


def run_key(text, gains, labels):
    """The journal key of one run: scenario text, gains, requirement labels."""
    return hashlib.sha256(f"{JOURNAL_VERSION}\n{labels}\n{json.dumps([float(g) for g in gains])}\n{text}"
                          .encode()).hexdigest()


class Journal:
    """Finished runs, ``{"version", "runs": {key: [values]}}``, in one JSON file written atomically."""

    def __init__(self, path, resume):
        self.path, self.runs, self._saved = Path(path), {}, 0.0
        if resume and self.path.is_file():
            data = read_json(self.path)
            if not isinstance(data, dict) or data.get("version") != JOURNAL_VERSION or not isinstance(
                    data.get("runs"), dict):
                raise UserError(f"{self.path}: not a physics tuning journal (version {JOURNAL_VERSION}); "
                                "delete it or run without --resume")
            self.runs = {k: [float(v) for v in vals] for k, vals in data["runs"].items()}
        self.reused = len(self.runs)

    def save(self, force=True):
        if not force and time.monotonic() - self._saved < 5.0:
            return
        try:
            write_atomic(self.path, json.dumps({"version": JOURNAL_VERSION, "runs": {
                k: [v if math.isfinite(v) else "inf" for v in vals] for k, vals in self.runs.items()}}) + "\n")
        except OSError as err:
            raise UserError(f"{self.path}: cannot write: {err.strerror or err}") from None
        self._saved = time.monotonic()
