"""Read a bag written by ``eco-record`` (or any rosbag2/MCAP bag), tolerating damage.

:func:`read_bag` streams the MCAP file record by record (it does not need the summary at the end),
so a bag cut short — a killed recorder, a full disk, a partial copy — still yields every message
up to the damage, and ``problems`` says what is wrong ("… truncated after 1234 messages at byte …",
"metadata.yaml: …"). Messages come in file order, which for eco-record is (step, topic, arrival).
Each message is (topic, log_time_ns, step, data); ``step`` is the MCAP sequence eco-record writes.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import yaml
from mcap.records import Channel, Message, Metadata, Schema
from mcap.stream_reader import StreamReader

from eco_driver.bag import BagError


@dataclass
class BagContents:
    path: Path
    mcap_path: Path | None = None
    metadata: dict | None = None
    topics: dict = field(default_factory=dict)          # topic -> type
    schemas: dict = field(default_factory=dict)         # type -> ros2msg text
    messages: list = field(default_factory=list)        # (topic, log_ns, step, data)
    mcap_metadata: dict = field(default_factory=dict)   # name -> dict
    problems: list = field(default_factory=list)
    complete: bool = False                              # the MCAP footer was reached

    def by_topic(self, topic: str) -> list:
        return [m for m in self.messages if m[0] == topic]

    def counts(self) -> dict:
        out = {t: 0 for t in self.topics}
        for m in self.messages:
            out[m[0]] = out.get(m[0], 0) + 1
        return out


def _find_mcap(path: Path, contents: BagContents) -> Path:
    if path.is_file():
        return path
    if not path.is_dir():
        raise BagError(f"{path}: no such bag (neither a bag folder nor an .mcap file)")
    meta = path / "metadata.yaml"
    if meta.is_file():
        try:
            contents.metadata = yaml.safe_load(meta.read_text())["rosbag2_bagfile_information"]
        except (yaml.YAMLError, KeyError, TypeError) as e:
            contents.problems.append(f"{meta}: unreadable ({type(e).__name__}: {e}); reading the .mcap alone")
    else:
        contents.problems.append(f"{meta}: missing; reading the .mcap alone")
    files = []
    if contents.metadata:
        files = [path / Path(p).name for p in contents.metadata.get("relative_file_paths", [])]
        missing = [str(f) for f in files if not f.is_file()]
        if missing:
            contents.problems.append(f"metadata.yaml names missing file(s): {', '.join(missing)}")
            files = [f for f in files if f.is_file()]
    if not files:
        files = sorted(path.glob("*.mcap"))
    if not files:
        raise BagError(f"{path}: no .mcap file in the bag folder")
    return files[0]


def read_bag(path: str | Path, topics: set[str] | None = None) -> BagContents:
    """Everything readable in the bag at ``path`` (a bag folder or an .mcap file)."""
    path = Path(path)
    contents = BagContents(path)
    mcap_path = _find_mcap(path, contents)
    contents.mcap_path = mcap_path
    size = mcap_path.stat().st_size
    channels: dict[int, str] = {}
    schema_names: dict[int, str] = {}
    with open(mcap_path, "rb") as f:
        try:
            for record in StreamReader(f, skip_magic=False, validate_crcs=True).records:
                if isinstance(record, Schema):
                    schema_names[record.id] = record.name
                    contents.schemas[record.name] = record.data.decode()
                elif isinstance(record, Channel):
                    channels[record.id] = record.topic
                    contents.topics[record.topic] = schema_names.get(record.schema_id, "")
                elif isinstance(record, Message):
                    topic = channels.get(record.channel_id)
                    if topic is None:
                        contents.problems.append(f"message on unknown channel {record.channel_id}")
                        continue
                    if topics is None or topic in topics:
                        contents.messages.append((topic, record.log_time, record.sequence, record.data))
                elif isinstance(record, Metadata):
                    contents.mcap_metadata[record.name] = dict(record.metadata)
            contents.complete = True
        except Exception as e:  # mcap raises several types for a cut or corrupt file
            contents.problems.append(
                f"{mcap_path.name}: truncated or corrupt after {len(contents.messages)} messages "
                f"(at byte {f.tell()} of {size}): {type(e).__name__}: {e}; the rest is lost")
    if contents.metadata and contents.complete:
        want = contents.metadata.get("message_count")
        if topics is None and want is not None and want != len(contents.messages):
            contents.problems.append(f"metadata.yaml says {want} messages, the .mcap holds "
                                     f"{len(contents.messages)}")
    return contents


def decoder(contents: BagContents):
    """A function (topic, data) -> decoded message, with the installed message classes (rclpy's
    C deserializer) where importable, else from the schema embedded in the bag (mcap_ros2)."""
    import importlib

    cache = {}

    def make(topic):
        t = contents.topics[topic]
        try:
            from rclpy.serialization import deserialize_message

            pkg, sub, name = t.split("/")
            cls = getattr(importlib.import_module(f"{pkg}.{sub}"), name)
            return lambda data: deserialize_message(data, cls)
        except (ImportError, AttributeError, ValueError):
            from mcap.records import Schema as S
            from mcap_ros2.decoder import DecoderFactory

            schema = S(id=1, name=t, encoding="ros2msg", data=contents.schemas[t].encode())
            return DecoderFactory().decoder_for("cdr", schema)

    def decode(topic: str, data: bytes):
        fn = cache.get(topic)
        if fn is None:
            fn = cache[topic] = make(topic)
        return fn(data)

    return decode


def _field_names(obj) -> list[str]:
    fields = getattr(obj, "get_fields_and_field_types", None)
    if fields is not None:
        return list(fields())
    slots = getattr(obj, "__slots__", None)
    return list(slots) if slots else [k for k in vars(obj) if not k.startswith("_")]


def flatten(obj, prefix: str = "") -> dict:
    """Decoded message -> {dotted field: scalar}; arrays become field[i]."""
    out = {}
    for name in _field_names(obj):
        value = getattr(obj, name)
        key = f"{prefix}{name}"
        if isinstance(value, (int, float, str, bool)) or value is None:
            out[key] = value
        elif isinstance(value, (bytes, bytearray)):
            out[key] = value.hex()
        elif hasattr(value, "__len__") and not hasattr(value, "get_fields_and_field_types"):
            for k, v in enumerate(value):
                if isinstance(v, (int, float, str, bool)) or hasattr(v, "item"):
                    out[f"{key}[{k}]"] = v.item() if hasattr(v, "item") else v
                else:
                    out.update(flatten(v, f"{key}[{k}]."))
        else:
            out.update(flatten(value, key + "."))
    return out


def config_of(contents: BagContents) -> tuple[dict | None, str | None]:
    """(configuration dict, source): the sim's /eco_sim/config when the bag has it, with the
    recorder's notes from /eco_record/config added under ``recorder_notes`` (``driver``,
    ``recorder``) and ``driver`` filled from them; else /eco_record/config alone."""
    from eco_driver.bag.run_config import CONFIG_TOPIC, SIM_CONFIG_TOPIC

    decode = decoder(contents)
    found = {}
    for topic in (SIM_CONFIG_TOPIC, CONFIG_TOPIC):
        msgs = contents.by_topic(topic)
        if msgs:
            try:
                found[topic] = yaml.safe_load(decode(topic, msgs[-1][3]).data)
            except Exception as e:
                contents.problems.append(f"{topic}: configuration unreadable: {e}")
    sim, rec = found.get(SIM_CONFIG_TOPIC), found.get(CONFIG_TOPIC)
    if isinstance(sim, dict):
        cfg = dict(sim)
        if isinstance(rec, dict):
            cfg["recorder_notes"] = {"driver": rec.get("driver", ""), "recorder": rec.get("recorder", {})}
            cfg.setdefault("driver", rec.get("driver", ""))
        return cfg, SIM_CONFIG_TOPIC
    if rec is not None:
        return rec, CONFIG_TOPIC
    return None, None
