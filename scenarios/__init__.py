"""Scenarios: scenario files, their loader, runner, reports and the CLI.

Depends on :mod:`vehicle` and :mod:`suspension`, never the other way round.
"""
