"""The platform's side of the landing, free of ROS and of the world: the deck's decisions
(deck_side.py) and what the platform tells the drone over the radio (reports.py)."""
