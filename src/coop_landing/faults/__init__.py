"""Faults: their specs (spec.py) and the hooks that break the parts they name."""
