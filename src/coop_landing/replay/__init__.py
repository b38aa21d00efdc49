"""Offline tuning: the drone side re-run on a recorded landing's inputs (drone_replay.py) and
what it shows against what was flown (report.py). ROS-free: ros/bag_inputs.py reads bags."""
