"""Write a rosbag2 directory: ``metadata.yaml`` and one MCAP file with ros2msg schemas.

The MCAP file (``<bag>/<bag>_0.mcap``, profile ``ros2``) holds one schema per type (encoding
``ros2msg``, the full definition from :mod:`.msgdefs`), one channel per topic (``cdr``), chunked
and compressed (zstd or lz4) and indexed, with every CRC MCAP has (each chunk's, the data
section's, the summary's). Each message's MCAP ``sequence`` is its sim step index.
``metadata.yaml`` (rosbag2 format version 9) is written when the bag is opened, rewritten every
``metadata_interval_s`` while recording, and written last on :meth:`BagWriter.close`, so that what a
stop leaves behind always opens. The configuration of the run goes into ``custom_data`` and into an
MCAP metadata record.

What a kill (SIGKILL, power cut) can lose is bounded: the open chunk is written out (with its
message indexes, and the file flushed to the operating system) once it is ``flush_interval_s`` of
wall time old, at the next :meth:`~BagWriter.write` or :meth:`~BagWriter.tick`, so the file on disk
is always a readable MCAP data section up to at most that long ago; only the summary and footer are
missing, which ``eco-bag repair`` rebuilds (:mod:`eco_driver.bag.repair`).

Failures are errors at the start, never half-written surprises: an existing bag ("… exists
already, not overwriting"), a missing or unwritable folder.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import yaml
from mcap.writer import CompressionType, Writer

from eco_driver.bag import BagError
from eco_driver.bag.msgdefs import definition, normalize

COMPRESSIONS = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4, "none": CompressionType.NONE}
METADATA_VERSION = 9


def check_new_bag_path(path: str | Path) -> Path:
    """``path`` if a bag can be created there; a :class:`BagError` saying why not otherwise."""
    path = Path(path)
    if path.exists():
        hint = ""
        if path.is_dir() and any(not _closed(f) for f in path.glob("*.mcap")):
            hint = "; its MCAP file was not closed (a killed recorder's?): `eco-bag repair` rewrites it"
        raise BagError(f"bag {path} exists already, not overwriting (choose another name or delete it){hint}")
    parent = path.absolute().parent
    if not parent.is_dir():
        raise BagError(f"cannot create bag {path}: folder {parent} does not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise BagError(f"cannot create bag {path}: folder {parent} is not writable")
    return path


def _closed(mcap: Path) -> bool:
    """Whether an MCAP file ends with its closing magic (a finished file)."""
    try:
        with open(mcap, "rb") as f:
            f.seek(-8, os.SEEK_END)
            return f.read(8) == b"\x89MCAP0\r\n"
    except OSError:
        return False


SAFE_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)
"""libyaml's emitter where PyYAML has it: 0.65 ms instead of 4.7 ms per metadata.yaml of a bag with
its dozen topics (written every ``metadata_interval_s`` while recording); same data, lines wrapped
differently."""


class BagWriter:
    """One rosbag2/MCAP bag being written. Use :meth:`write`, then :meth:`close` (idempotent)."""

    def __init__(self, path: str | Path, compression: str = "zstd", chunk_size: int = 1 << 20,
                 custom_data: dict | None = None, metadata_interval_s: float = 2.0,
                 library: str = "eco-record", flush_interval_s: float = 1.0,
                 file_name: str | None = None):
        if compression not in COMPRESSIONS:
            raise BagError(f"compression {compression!r}: expected one of {', '.join(COMPRESSIONS)}")
        self.path = check_new_bag_path(path)
        try:
            self.path.mkdir()
        except OSError as e:
            raise BagError(f"cannot create bag {path}: {e.strerror}") from None
        self.file_name = file_name or f"{self.path.name}_0.mcap"
        self.compression = compression
        self.custom_data = {str(k): str(v) for k, v in (custom_data or {}).items()}
        self.metadata_interval_s = metadata_interval_s
        self._stream = open(self.path / self.file_name, "wb")
        self._writer = Writer(self._stream, chunk_size=chunk_size, compression=COMPRESSIONS[compression],
                              enable_crcs=True, enable_data_crcs=True)
        self.flush_interval_s = flush_interval_s
        self._chunk_opened: float | None = None     # wall time of the open chunk's first message
        self._writer.start(profile="ros2", library=library)
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self.topics: dict[str, dict] = {}          # topic -> {type, count, qos}
        self.message_count = 0
        self.start_ns: int | None = None
        self.end_ns: int | None = None
        self.closed = False
        self._last_meta = 0.0
        self.write_metadata()

    def add_topic(self, topic: str, type_name: str, offered_qos: str = "",
                  schema_text: str | None = None) -> None:
        """A channel for ``topic``; the schema is the installed definition of ``type_name``, or
        ``schema_text`` (a bag's own, when copying one)."""
        if topic in self._channels:
            return
        t = normalize(type_name)
        if t not in self._schemas:
            text = schema_text if schema_text is not None else definition(t)
            self._schemas[t] = self._writer.register_schema(t, "ros2msg", text.encode())
        self._channels[topic] = self._writer.register_channel(
            topic, "cdr", self._schemas[t], metadata={"offered_qos_profiles": offered_qos})
        self.topics[topic] = {"type": t, "count": 0, "qos": offered_qos}

    def add_metadata(self, name: str, data: dict) -> None:
        self._writer.add_metadata(name, {str(k): str(v) for k, v in data.items()})

    def write(self, topic: str, data: bytes, log_time_ns: int, step: int) -> None:
        self._writer.add_message(self._channels[topic], log_time=int(log_time_ns), data=data,
                                 publish_time=int(log_time_ns), sequence=int(step) & 0xFFFFFFFF)
        self.topics[topic]["count"] += 1
        self.message_count += 1
        if self.start_ns is None or log_time_ns < self.start_ns:
            self.start_ns = log_time_ns
        if self.end_ns is None or log_time_ns > self.end_ns:
            self.end_ns = log_time_ns
        now = time.monotonic()
        if self._chunk_opened is None:
            self._chunk_opened = now
        self.tick(now)

    def tick(self, now: float | None = None) -> None:
        """Write the open chunk out once it is ``flush_interval_s`` old, and metadata.yaml every
        ``metadata_interval_s``: call it when idle too (a paused sim), so nothing waits in memory."""
        if self.closed:
            return
        now = time.monotonic() if now is None else now
        if self._chunk_opened is not None and now - self._chunk_opened >= self.flush_interval_s:
            self._chunk_opened = None
            self._writer.flush()           # finishes the chunk, writes its indexes, flushes the file
        if now - self._last_meta > self.metadata_interval_s:
            self._last_meta = now
            self.write_metadata()

    def metadata(self) -> dict:
        start = self.start_ns or 0
        duration = (self.end_ns - start) if self.end_ns is not None else 0
        return {"rosbag2_bagfile_information": {
            "version": METADATA_VERSION,
            "storage_identifier": "mcap",
            "duration": {"nanoseconds": duration},
            "starting_time": {"nanoseconds_since_epoch": start},
            "message_count": self.message_count,
            "topics_with_message_count": [
                {"topic_metadata": {"name": topic, "type": info["type"], "serialization_format": "cdr",
                                    "offered_qos_profiles": info["qos"], "type_description_hash": ""},
                 "message_count": info["count"]}
                for topic, info in self.topics.items()],
            "compression_format": "",
            "compression_mode": "",
            "relative_file_paths": [self.file_name],
            "files": [{"path": self.file_name, "starting_time": {"nanoseconds_since_epoch": start},
                       "duration": {"nanoseconds": duration}, "message_count": self.message_count}],
            "custom_data": dict(self.custom_data),
            "ros_distro": "jazzy",
        }}

    def write_metadata(self) -> None:
        """Write metadata.yaml atomically (a temporary file renamed over the old one)."""
        tmp = self.path / "metadata.yaml.tmp"
        with open(tmp, "w") as f:
            yaml.dump(self.metadata(), f, Dumper=SAFE_DUMPER, sort_keys=False, allow_unicode=True)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, self.path / "metadata.yaml")

    def close(self) -> None:
        """Finish the MCAP file (chunk, indexes, summary, footer) and write the final metadata."""
        if self.closed:
            return
        self.closed = True
        try:
            self._writer.finish()
            self._stream.flush()
            os.fsync(self._stream.fileno())
        finally:
            self._stream.close()
            self.write_metadata()
