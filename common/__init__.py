"""Plumbing every layer shares: one-line errors, the CLI wrapper, file readers and atomic writes,
number validation, and the check that this Python is the project's environment.

No mathematics lives here (that is `derivations`), and nothing here imports a project package.
"""
