"""Read the sim time and step out of serialized (CDR) messages without deserializing them.

A ROS 2 message on the wire is a 4-byte encapsulation header (byte 1: 0x01 little endian, 0x00 big
endian) and the XCDR1 body, aligned relative to the body start. A message starting with
``std_msgs/Header`` begins ``int32 sec, uint32 nanosec, string frame_id`` (uint32 length including
the NUL, then the bytes); an eco_msgs state then has ``uint64 step`` at the next multiple of 8.
``rosgraph_msgs/Clock`` is ``int32 sec, uint32 nanosec``.
"""

from __future__ import annotations

import struct

NS_PER_S = 1_000_000_000


def _endian(data: bytes) -> str:
    return "<" if data[1] == 1 else ">"


def stamp_and_step(data: bytes, layout: str) -> tuple[int | None, int | None]:
    """(sim time ns or None, step or None) of a serialized message of the given layout."""
    if layout == "none" or len(data) < 12:
        return None, None
    e = _endian(data)
    sec, nanosec = struct.unpack_from(e + "iI", data, 4)
    t_ns = sec * NS_PER_S + nanosec
    if layout != "header+step":
        return t_ns, None
    (n,) = struct.unpack_from(e + "I", data, 12)
    end = 16 + n - 4                      # body offset after the frame_id bytes
    pos = 4 + ((end + 7) & ~7)            # uint64 aligned to 8 within the body
    if pos + 8 > len(data):
        return t_ns, None
    (step,) = struct.unpack_from(e + "Q", data, pos)
    return t_ns, step
