"""
The mission's tf frames: ``/tf`` world -> each robot, ``/tf_static`` world -> map.

The frame tree (docs/crazyswarm.md "tf frames"):

- ``world``: the root, the frame of every pose, path, grid and marker the mission publishes
  (``ros_protocol.FRAME``); x, y are the map's metric coordinates, z up. Crazyswarm2 calls
  its motion-capture frame ``world`` too.
- ``map``: the nav2 map's frame, the identity under ``world`` (``/tf_static``, from the
  world node), so a viewer whose fixed frame is ``map`` shows the same scene. The grids
  (``/booby/zone_map``, ``/booby/coverage``) are published in ``world``; their
  ``info.origin`` is the map YAML's origin, as map_server's.
- ``<robot>`` (``cf1``, ...): each robot, under ``world`` (``/tf``), at its pose rate. In a
  real-time mission the robots' server publishes them (Crazyswarm2's does, and so does the
  stand-in); in a simulated one each uav node, with its ``/<uav>/pose``.

QoS as tf2's broadcasters: ``/tf`` reliable, volatile, keep-last 100 (the ``ordered``
class of ``ros_protocol.qos`` at depth 100); ``/tf_static`` reliable, transient local,
keep-last 1 (``latched``).
"""

from typing import Iterable, Tuple

from .. import ros_protocol as rp
from ..protocol.topics import topic

# the topic table's QoS classes; /tf keeps tf2's depth of 100
TF_QOS = rp.qos(topic('tf').qos, depth=100)
TF_STATIC_QOS = rp.qos(topic('tf_static').qos)


def tf_available() -> bool:
    """Whether the tf2_msgs types are installed (``scripts/build_interfaces``, or ROS 2's)."""
    try:
        import tf2_msgs.msg  # noqa: F401
    except ImportError:
        return False
    return True


def transforms(stamp, children: Iterable[Tuple[str, float, float, float]],
               parent: str = rp.FRAME):
    """
    Return a tf2_msgs/TFMessage: ``parent`` -> each (child, x, y, z) m, no rotation.

    :param stamp: builtin_interfaces/Time of every transform.
    """
    from geometry_msgs.msg import TransformStamped
    from tf2_msgs.msg import TFMessage
    msg = TFMessage()
    for child, x, y, z in children:
        tf = TransformStamped()
        tf.header.stamp = stamp
        tf.header.frame_id = parent
        tf.child_frame_id = child
        tf.transform.translation.x, tf.transform.translation.y, tf.transform.translation.z = \
            float(x), float(y), float(z)
        tf.transform.rotation.w = 1.0
        msg.transforms.append(tf)
    return msg


def tf_publisher(node):
    """Return a ``/tf`` publisher of ``node`` (tf2's QoS)."""
    from tf2_msgs.msg import TFMessage
    return node.create_publisher(TFMessage, rp.TOPIC_TF, TF_QOS)


def publish_static_map_frame(node):
    """
    Publish ``/tf_static`` world -> map (identity) once; returns the publisher (keep it).

    Without the tf2_msgs types it publishes nothing and returns None.
    """
    if not tf_available():
        return None
    from tf2_msgs.msg import TFMessage
    pub = node.create_publisher(TFMessage, rp.TOPIC_TF_STATIC, TF_STATIC_QOS)
    pub.publish(transforms(node.get_clock().now().to_msg(), [(rp.FRAME_MAP, 0.0, 0.0, 0.0)]))
    return pub
