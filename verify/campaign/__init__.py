"""Robustness campaigns on Dask: grids or Monte-Carlo sets of closed-loop runs, resumable.

``python -m verify.campaign SPEC.toml``; `spec` reads the spec, `runner` runs tasks and keeps
the results store, `report` writes tables, worst cases and plots; `plan` runs a report's named
runs (``kind = "plan"``, e.g. ``verify/physics/report.toml``) on the same runner.
"""
