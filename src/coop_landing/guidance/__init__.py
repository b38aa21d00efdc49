"""Guidance: the cooperative method, its ablations (ablations.py) and the baselines of
Table II."""

from coop_landing.guidance.ablations import ABLATIONS

BASELINES = ("falanga", "hover_descend", "ibvs")
METHODS = ("proposed", *BASELINES, *ABLATIONS)
