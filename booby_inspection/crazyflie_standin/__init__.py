"""A stand-in for Crazyswarm2's crazyflie_server: simulated robots behind the same interface."""
