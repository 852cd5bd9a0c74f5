"""
rosbag2 bags in MCAP storage, written and read with the pure-Python ``rosbags`` library.

:class:`BagWriter` takes serialized (CDR) messages as ``(topic, type, bytes, stamp)``
and writes a bag folder (``<name>.mcap`` and ``metadata.yaml``) that ``ros2 bag
info``/``play`` and Foxglove open; it counts what it wrote per topic. :func:`bag_counts`
and :func:`read_messages` read a bag back. No ROS import.
"""

import os
import sys
from typing import Dict, Iterator, Optional, Tuple

from .. import ros_protocol as rp
from ..core.errors import ConfigError

TYPESTORE = 'ROS2_JAZZY'
INTERFACES = 'booby_interfaces'


def typestore():
    """
    Return a rosbags type store of every type the mission publishes (blocks on file I/O).

    ROS 2 Jazzy's types, and booby_interfaces' registered from their ``.msg`` files
    (:func:`interface_folder`).
    """
    from rosbags.typesys import get_types_from_msg, get_typestore, Stores
    store = get_typestore(getattr(Stores, TYPESTORE))
    folder = interface_folder()
    types = {}
    for name in sorted(os.listdir(folder)):
        if name.endswith('.msg'):
            with open(os.path.join(folder, name), encoding='utf-8') as f:
                types.update(get_types_from_msg(f.read(), f'{INTERFACES}/msg/{name[:-4]}'))
    store.register(types)
    return store


def interface_folder() -> str:
    """
    Return the folder of booby_interfaces' ``.msg`` files.

    The source tree's (``interfaces/booby_interfaces/msg``), else the installed
    package's (``share/booby_interfaces/msg`` of the first ament prefix on
    ``AMENT_PREFIX_PATH`` that has it, else of the Python prefix: the venv that
    ``scripts/build_interfaces`` built it into). ConfigError if there is none.
    """
    here = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    prefixes = os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) + [sys.prefix]
    for folder in [os.path.join(here, 'interfaces', INTERFACES, 'msg')] + \
            [os.path.join(p, 'share', INTERFACES, 'msg') for p in prefixes if p]:
        if os.path.isdir(folder):
            return folder
    raise ConfigError(f'the {INTERFACES} message definitions are not installed '
                      '(scripts/build_interfaces, or colcon build on a ROS machine)')


def offered_qos(kind: str):
    """Return the rosbags ``Qos`` of a publisher of QoS class ``kind`` (ros_protocol.qos)."""
    from rosbags.interfaces import (Qos, QosDurability, QosHistory, QosLiveliness,
                                    QosReliability, QosTime)
    zero = QosTime(0, 0)

    def profile(depth, history, reliability, durability):
        return Qos(history, depth, reliability, durability, zero, zero,
                   QosLiveliness.AUTOMATIC, zero, False)
    if kind == 'default':
        return profile(10, QosHistory.KEEP_LAST, QosReliability.RELIABLE,
                       QosDurability.VOLATILE)
    return rp._qos(kind, QosDurability, QosHistory, profile, QosReliability)


def message_definition(store, msgtype: str) -> str:
    """Return the ``ros2msg`` text of ``msgtype`` with its dependencies (Foxglove schemas)."""
    return store.generate_msgdef(msgtype, ros_version=2)[0]


class BagWriter:
    """
    A rosbag2 bag being written (MCAP storage, format version 9); blocks on file I/O.

    :param path: the bag folder to create (it must not exist yet).
    :param topics: topic -> (type, QoS class) known in advance (more may be added).
    :param compress: zstd-compress the MCAP chunks (MCAP's own compression, which
        Foxglove and rosbag2's MCAP storage read).

    """

    def __init__(self, path: str, topics: Optional[Dict[str, Tuple[str, str]]] = None,
                 compress: bool = True):
        try:
            from rosbags.rosbag2 import StoragePlugin, Writer
            from rosbags.rosbag2.enums import CompressionFormat, CompressionMode
        except ImportError:     # pragma: no cover - setup.py installs it
            raise ConfigError('recording needs the rosbags package (pip install rosbags)') \
                from None
        if os.path.exists(path):
            raise ConfigError(f'bag folder {path}: exists already (rosbag2 writes a new '
                              'folder; choose another name or remove it)')
        parent = os.path.dirname(os.path.abspath(path))
        os.makedirs(parent, exist_ok=True)
        self.path = path
        self.store = typestore()
        self._writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
        if compress:
            self._writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
        self._writer.open()
        self._connections = {}
        self.counts: Dict[str, int] = {}
        self.closed = False
        for topic, (msgtype, kind) in (topics or {}).items():
            self.add_topic(topic, msgtype, kind)

    def add_topic(self, topic: str, msgtype: str, kind: str = 'ordered') -> None:
        """Register ``topic`` of rosbag2 type ``msgtype`` (publisher QoS class ``kind``)."""
        if topic in self._connections:
            return
        self._connections[topic] = self._writer.add_connection(
            topic, msgtype, typestore=self.store, offered_qos_profiles=[offered_qos(kind)])
        self.counts[topic] = 0

    def write(self, topic: str, data: bytes, stamp_ns: int) -> None:
        """Write one serialized message of a registered ``topic`` received at ``stamp_ns``."""
        self._writer.write(self._connections[topic], int(stamp_ns), data)
        self.counts[topic] += 1

    def close(self) -> None:
        """Finish the MCAP file and write metadata.yaml (idempotent; blocks on file I/O)."""
        if not self.closed:
            self.closed = True
            self._writer.close()


def bag_counts(path: str) -> Dict[str, int]:
    """Return topic -> message count of the bag at ``path`` (from its metadata.yaml)."""
    from rosbags.rosbag2 import Reader
    with Reader(path) as reader:
        counts: Dict[str, int] = {}
        for conn in reader.connections:
            counts[conn.topic] = counts.get(conn.topic, 0) + conn.msgcount
        return counts


def read_messages(path: str, topics=None) -> Iterator[Tuple[str, int, object]]:
    """Yield ``(topic, log time ns, decoded message)`` of the bag at ``path``, in time order."""
    from rosbags.rosbag2 import Reader
    store = typestore()
    with Reader(path) as reader:
        conns = [c for c in reader.connections if topics is None or c.topic in topics]
        for conn, stamp, raw in reader.messages(connections=conns):
            yield conn.topic, stamp, store.deserialize_cdr(raw, conn.msgtype)
