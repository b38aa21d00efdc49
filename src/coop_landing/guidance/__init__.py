"""Guidance: the cooperative method and the baselines of Table II."""

METHODS = ("proposed", "falanga", "hover_descend", "ibvs")
