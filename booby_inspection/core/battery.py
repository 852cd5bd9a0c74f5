"""
A Crazyflie battery's voltage and its state of charge (ROS-free).

Crazyswarm2 reports a robot's battery as a voltage (``/<cf>/status``
``battery_voltage``, V). The mission plans in joules. This module maps one to the
other with a linear model of the Crazyflie's 1-cell LiPo between ``EMPTY_V`` (the
firmware's low-power cut-off region) and ``FULL_V``: a documented approximation (a
real discharge curve is flat in the middle and steep at the ends), used by the
stand-in server to report its simulated energy and by the Crazyswarm2 backend to
read it back, so the two agree exactly; on hardware it errs on the safe side near
empty, where the real curve drops fastest.
"""

EMPTY_V = 3.0       # V at 0 % (Crazyflie 2.x shuts down near here)
FULL_V = 4.2        # V at 100 %
LOW_POWER_V = 3.2   # V below which the stand-in reports PM_STATE_LOW_POWER


def voltage(fraction: float) -> float:
    """Return the battery voltage, V, when it is ``fraction`` (0..1) full."""
    fraction = min(1.0, max(0.0, float(fraction)))
    return EMPTY_V + fraction * (FULL_V - EMPTY_V)


def charge(volts: float) -> float:
    """Return how full (0..1) a battery is that reads ``volts`` V."""
    return min(1.0, max(0.0, (float(volts) - EMPTY_V) / (FULL_V - EMPTY_V)))
