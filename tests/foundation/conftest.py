"""Shared helpers of the foundation tests: where eco_msgs lives and how to fill a message."""

import re
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parents[2]
ECO_MSGS_DIR = REPO_ROOT / "ros_ws" / "src" / "eco_msgs"

MSG_NAMES = sorted(p.stem for p in (ECO_MSGS_DIR / "msg").glob("*.msg"))
SRV_NAMES = sorted(p.stem for p in (ECO_MSGS_DIR / "srv").glob("*.srv"))

_FLOAT_TYPES = {"float32", "float64", "double", "float"}
_INT_RANGES = {
    "int8": (-128, 127), "uint8": (0, 255), "byte": (0, 255), "octet": (0, 255),
    "int16": (-2**15, 2**15 - 1), "uint16": (0, 2**16 - 1),
    "int32": (-2**31, 2**31 - 1), "uint32": (0, 2**32 - 1),
    "int64": (-2**63, 2**63 - 1), "uint64": (0, 2**64 - 1),
}


def fill_message(msg, seed: int = 1):
    """Set every field of ``msg`` (recursively) to a distinct, non-default value; return it.

    Values depend on the field's position and ``seed`` only, so two calls with the same seed give
    equal messages. Integers use the high end of their range (so byte order and width matter);
    floats carry a fractional part; bools are True; strings are non-ASCII.
    """
    for index, (name, type_name) in enumerate(msg.get_fields_and_field_types().items()):
        k = seed + index
        if type_name in _FLOAT_TYPES:
            value = 1000.0 * k + 0.5 ** (k % 7 + 1)
        elif type_name in _INT_RANGES:
            low, high = _INT_RANGES[type_name]
            value = high - k if name != "nanosec" else 999_999_000 + k
        elif type_name in ("bool", "boolean"):
            value = True
        elif type_name == "string":
            value = f"eco-{name}-{k}-γ"
        elif "/" in type_name and "[" not in type_name and "<" not in type_name:
            fill_message(getattr(msg, name), seed=k * 10)
            continue
        else:
            raise NotImplementedError(
                f"fill_message: no filler for field {name!r} of type {type_name!r}; add one"
            )
        setattr(msg, name, value)
    return msg


def interface_classes():
    """(label, class) for every eco_msgs message and service request/response."""
    import eco_msgs.msg
    import eco_msgs.srv

    classes = [(f"msg/{n}", getattr(eco_msgs.msg, n)) for n in MSG_NAMES]
    for n in SRV_NAMES:
        srv = getattr(eco_msgs.srv, n)
        classes += [(f"srv/{n}_Request", srv.Request), (f"srv/{n}_Response", srv.Response)]
    return classes


def field_lines(text: str):
    """(type, name, comment) of each field line of a .msg/.srv section (no constants here)."""
    out = []
    for raw in text.splitlines():
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        m = re.match(r"^(\S+)\s+(\w+)\s*(?:#\s*(.*))?$", line)
        assert m, f"cannot parse field line {raw!r}"
        out.append((m.group(1), m.group(2), m.group(3) or ""))
    return out


@pytest.fixture
def fill():
    return fill_message


def pytest_generate_tests(metafunc):
    """Parametrize ``interface`` (label, class) over every eco_msgs type, and ``msg_name`` /
    ``srv_name`` over the interface files, so a new .msg/.srv file is tested without edits."""
    if "interface" in metafunc.fixturenames:
        classes = interface_classes()
        metafunc.parametrize("interface", classes, ids=[label for label, _ in classes])
    if "msg_name" in metafunc.fixturenames:
        metafunc.parametrize("msg_name", MSG_NAMES)
    if "srv_name" in metafunc.fixturenames:
        metafunc.parametrize("srv_name", SRV_NAMES)


@pytest.fixture
def eco_msgs_dir():
    return ECO_MSGS_DIR


@pytest.fixture
def repo_root():
    return REPO_ROOT


@pytest.fixture
def parse_fields():
    return field_lines
