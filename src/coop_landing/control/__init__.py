"""Controllers: the quadrotor's geometric tracking controller (Eq. 8-10)."""
