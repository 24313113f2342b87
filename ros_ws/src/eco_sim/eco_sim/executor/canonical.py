"""Canonical CDR bytes of a message, for digests that compare runs bit for bit.

Fast DDS's serializer leaves CDR alignment padding uninitialised: the same message serialises to
bytes that differ in the padding from run to run (seen here after a string field). A digest of
the raw bytes would therefore differ between identical runs. :func:`canonical_cdr` deserialises
the bytes with rosbags' pure-Python CDR codec and serialises them again, which writes every
padding byte as zero: equal messages give equal bytes, and every field's bytes are the
middleware's own.
"""

from __future__ import annotations

from pathlib import Path

_TYPESTORE = None


def typestore():
    global _TYPESTORE
    if _TYPESTORE is None:
        from ament_index_python.packages import get_package_share_directory
        from rosbags.typesys import Stores, get_types_from_msg, get_typestore
        ts = get_typestore(Stores.ROS2_JAZZY)
        types = {}
        for path in sorted((Path(get_package_share_directory("eco_msgs")) / "msg").glob("*.msg")):
            types.update(get_types_from_msg(path.read_text(), f"eco_msgs/msg/{path.stem}"))
        ts.register(types)
        _TYPESTORE = ts
    return _TYPESTORE


def type_name(msg_or_type) -> str:
    """``pkg/msg/Name`` of an rclpy message class or instance."""
    cls = msg_or_type if isinstance(msg_or_type, type) else type(msg_or_type)
    return f"{cls.__module__.split('.')[0]}/msg/{cls.__name__}"


def canonical_cdr(raw: bytes, name: str) -> bytes:
    """``raw`` CDR of type ``name`` (``pkg/msg/Name``) with every padding byte zero."""
    ts = typestore()
    return ts.serialize_cdr(ts.deserialize_cdr(raw, name), name)
