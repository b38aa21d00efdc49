"""Two-stage cooperative planner: Eq. 2 terminal state (stage one), min-jerk primitives."""
