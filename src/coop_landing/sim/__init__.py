"""The PyBullet world standing in for Gazebo: quadrotor, AGV with tilting deck, terrain
with no-landing zones, cameras, and a simulated flight controller speaking MAVLink.
The only package besides `ros` that may import a simulator or middleware (pybullet)."""
