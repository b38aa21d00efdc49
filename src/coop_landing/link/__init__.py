"""Links to the outside: MAVLink to PX4 (or the simulated FC), and the drone<->platform
radio."""
