"""State estimation: the bidirectional EKF of the drone and platform positions."""
