"""
The live view: a Foxglove WebSocket server on 127.0.0.1 carrying the mission's topics.

:class:`FoxgloveLive` takes the same serialized (CDR) messages as the bag writer and
logs each on a Foxglove channel with its ``ros2msg`` schema (message encoding ``cdr``),
so Foxglove decodes them as it does a ROS 2 bridge's. Uses ``foxglove-sdk``; no ROS import.
"""

from typing import Dict

from .bag import message_definition, typestore
from ..core.errors import ConfigError

HOST = '127.0.0.1'


class FoxgloveLive:
    """
    A Foxglove WebSocket server of the mission (non-blocking; the SDK serves in threads).

    :param port: TCP port on 127.0.0.1 (0: any free one; :attr:`port` says which).

    """

    def __init__(self, port: int = 8765):
        try:
            import foxglove
        except ImportError:     # pragma: no cover - setup.py installs it
            raise ConfigError('--foxglove needs the foxglove-sdk package '
                              '(pip install foxglove-sdk)') from None
        self._foxglove = foxglove
        self.context = foxglove.Context()
        try:
            self.server = foxglove.start_server(name='booby_inspection', host=HOST,
                                                port=int(port), context=self.context)
        except Exception as exc:  # noqa: B902 - the SDK raises its own error types
            raise ConfigError(f'--foxglove {port}: cannot serve on {HOST}:{port} ({exc})') \
                from None
        self.port = int(self.server.port)
        self.store = typestore()
        self._channels: Dict[str, object] = {}
        self.counts: Dict[str, int] = {}

    def add_topic(self, topic: str, msgtype: str, kind: str = 'ordered') -> None:
        """Advertise ``topic`` of rosbag2 type ``msgtype`` (``kind``: unused, as the bag's)."""
        if topic in self._channels:
            return
        schema = self._foxglove.Schema(name=msgtype, encoding='ros2msg',   # as in the bag
                                       data=message_definition(self.store, msgtype).encode())
        self._channels[topic] = self._foxglove.Channel(
            topic, schema=schema, message_encoding='cdr', context=self.context)
        self.counts[topic] = 0

    def write(self, topic: str, data: bytes, stamp_ns: int) -> None:
        """Send one serialized message of a registered ``topic`` to every subscribed client."""
        self._channels[topic].log(bytes(data), log_time=int(stamp_ns))
        self.counts[topic] += 1

    def close(self) -> None:
        """Stop the server (idempotent)."""
        if self.server is not None:
            self.server.stop()
            self.server = None
