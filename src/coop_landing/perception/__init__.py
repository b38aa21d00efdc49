"""Perception: the AprilTag pattern and (later) detection and pose."""
