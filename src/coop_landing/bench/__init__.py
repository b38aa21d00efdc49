"""Benchmarks behind `coop-landing bench`: each module measures one subsystem."""
