"""
Hostile booby_interfaces messages for the fuzz tests: every field drawn over its whole type.

Typed messages cannot be malformed JSON; what a hostile writer can still send is any value
each field's type allows: integers at their type's extremes, NaN and infinities, names of
no UAV, unknown op names and roles, the wrong protocol version, sequences longer than the
fleet. :func:`messages` draws such messages of a class, from its field types.
"""

import importlib
import string

from booby_inspection import ros_protocol as rp
from hypothesis import strategies as st

NAMES = ['cf1', 'cf2', 'cf99', 'primary', 'idle', 'lost', 'join', 'temp', 'role', 'post',
         'take', 'withdraw', 'inspected', 'uav', 'metrics', '']
_INT = {'int8': 7, 'int16': 15, 'int32': 31, 'int64': 63}
_UINT = {'uint8': 8, 'uint16': 16, 'uint32': 32, 'uint64': 64, 'octet': 8}


def _integers(bits, signed):
    lo, hi = (-2 ** bits, 2 ** bits - 1) if signed else (0, 2 ** bits - 1)
    return st.one_of(st.integers(-3, 12).filter(lambda v: lo <= v <= hi),
                     st.sampled_from([lo, hi]), st.integers(lo, hi))


def scalar(kind):
    """Return a strategy of every value a field of ROS type ``kind`` can hold."""
    if kind in _INT:
        return _integers(_INT[kind], True)
    if kind in _UINT:
        return _integers(_UINT[kind], False)
    if kind in ('double', 'float'):
        return st.one_of(st.floats(allow_nan=True, allow_infinity=True,
                                   width=64 if kind == 'double' else 32),
                         st.sampled_from([0.0, -1.0, 1e-5, 3601.0]))
    if kind == 'boolean':
        return st.booleans()
    if kind == 'string':
        return st.one_of(st.sampled_from(NAMES), st.text(string.printable, max_size=12))
    raise ValueError(f'no strategy for {kind}')


def _field(kind, depth):
    if kind.startswith('sequence<'):
        inner, _, bound = kind[len('sequence<'):-1].partition(', ')
        limit = int(bound) if bound else 5
        return st.lists(_field(inner, depth), max_size=limit)
    if '/' in kind:
        package, name = kind.split('/')
        cls = getattr(importlib.import_module(f'{package}.msg'), name)
        return messages(cls, depth + 1)
    return scalar(kind)


@st.composite
def messages(draw, cls, depth=0):
    """Draw a message of rclpy class ``cls`` whose every field is hostile (see the module)."""
    msg = cls()
    for name, kind in cls.get_fields_and_field_types().items():
        if name == 'v':
            setattr(msg, name, draw(st.sampled_from([rp.VERSION] * 4 + [0, 2, 255])))
        elif not kind.startswith('sequence<') or depth < 2:
            value = draw(_field(kind, depth))
            setattr(msg, name, value)
    return msg
