"""Experiments: the in-process runner, scenarios, metrics, tables, Monte Carlo, plots."""
