"""Joystick mapping in the joy_teleop style: ``sensor_msgs/Joy`` axes and buttons → a pedal command.

A profile (``config/drivers/*.yaml``, schema :class:`JoyProfile`) says which axis is which pedal and
how to scale it, and which buttons are the deadman and the gear lever. Each axis value ``a`` (the joy
node gives −1..1) becomes a pedal position in two stages::

    v = clamp(scale · a + offset, low, high)           # low, high = 0, 1 (pedal) or −1, 1 (lever)
    p = 0                      if |v| ≤ dead_zone      # noise of a pedal at rest is ignored
        sign(v)(|v| − d)/(1 − d) otherwise             # and the rest of the travel is rescaled

A G29 pedal rests at +1 and reads −1 floored, so ``scale: -0.5, offset: 0.5`` maps it to 0..1. The
joy node reports 0.0 for an axis that has not moved since the device was opened (trigger axes that
rest at +1 would read as half pressed): with ``wait_until_moved`` such an axis counts as at rest
until it reports anything other than exactly 0.0.

Buttons act on their rising edge (one gear per press). With a ``deadman_button`` configured,
throttle is 0 unless that button is held; the brake axis always works.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional, Sequence

from eco_driver.command import PedalCommand, clamp, single_pedal
from eco_sim.config.loader import InvalidField, load


class JoyMappingError(ValueError):
    """A Joy message does not fit the profile (an axis or button index it does not have)."""


@dataclass(frozen=True)
class AxisMapping:
    """One joystick axis as a pedal (0..1) or as the single-pedal lever (−1..1)."""

    index: int = field(metadata={"min": 0, "unit": "-", "doc": "index into Joy.axes"})
    scale: float = field(default=1.0, metadata={"unit": "-", "doc": "v = scale * axis + offset"})
    offset: float = field(default=0.0, metadata={"unit": "-", "doc": "v = scale * axis + offset"})
    dead_zone: float = field(default=0.0, metadata={
        "min": 0.0, "max": 1.0, "max_exclusive": True, "unit": "-",
        "doc": "|v| at or below this reads as 0; the rest of the travel is rescaled to full"})
    wait_until_moved: bool = field(default=False, metadata={
        "doc": "treat the axis as at rest until the joy node reports a value other than 0.0"})

    def value(self, axis: float, low: float, high: float) -> float:
        v = clamp(self.scale * axis + self.offset, low, high)
        d = self.dead_zone
        if abs(v) <= d:
            return 0.0
        return (v - d) / (1.0 - d) if v > 0.0 else (v + d) / (1.0 - d)


@dataclass(frozen=True)
class JoyProfile:
    """A joystick profile: pedal axes (or one single-pedal lever), deadman, gear buttons, watchdog."""

    name: str = field(default="", metadata={"doc": "device this profile is for"})
    throttle: Optional[AxisMapping] = field(default=None, metadata={"doc": "throttle pedal axis"})
    brake: Optional[AxisMapping] = field(default=None, metadata={"doc": "brake pedal axis"})
    single_pedal: Optional[AxisMapping] = field(default=None, metadata={
        "doc": "one lever −1..1: brake | dead zone | throttle (instead of throttle and brake)"})
    single_pedal_dead_zone: float = field(default=0.1, metadata={
        "min": 0.0, "max": 1.0, "max_exclusive": True, "unit": "-",
        "doc": "lever travel around the centre that neither accelerates nor brakes"})
    deadman_button: Optional[int] = field(default=None, metadata={
        "min": 0, "doc": "button that must be held for throttle; null = no deadman"})
    gear_up_button: Optional[int] = field(default=None, metadata={"min": 0, "doc": "one gear up per press"})
    gear_down_button: Optional[int] = field(default=None, metadata={
        "min": 0, "doc": "one gear down per press (not below 1)"})
    neutral_button: Optional[int] = field(default=None, metadata={"min": 0, "doc": "select neutral (0)"})
    max_gear: int = field(default=5, metadata={"min": 1, "unit": "-", "doc": "highest gear the buttons select"})
    initial_gear: int = field(default=0, metadata={"min": 0, "unit": "-", "doc": "gear at start"})
    watchdog_timeout_s: float = field(default=0.5, metadata={
        "min": 0.0, "min_exclusive": True, "unit": "s",
        "doc": "sim time without a Joy message after which throttle is 0 and the brake applied"})
    watchdog_brake: float = field(default=1.0, metadata={
        "min": 0.0, "max": 1.0, "unit": "-", "doc": "brake applied by the watchdog"})

    def __post_init__(self):
        if self.single_pedal is not None and (self.throttle is not None or self.brake is not None):
            raise InvalidField("single_pedal", "with throttle/brake",
                               "either single_pedal or throttle and brake axes, not both")
        if self.single_pedal is None and self.throttle is None:
            raise InvalidField("throttle", None, "a throttle axis (or a single_pedal lever)")
        if self.initial_gear > self.max_gear:
            raise InvalidField("initial_gear", self.initial_gear, f"a gear 0..max_gear ({self.max_gear})")


def load_profile(path: str | Path, overrides: Sequence[str] = ()) -> JoyProfile:
    return load(JoyProfile, path, overrides)


class JoyMapper:
    """Turns successive Joy messages into pedal commands (holds the gear and the button edges)."""

    def __init__(self, profile: JoyProfile):
        self.profile = profile
        self.gear = profile.initial_gear
        self._buttons: tuple[int, ...] = ()
        self._moved: set[int] = set()

    def _axis(self, axes: Sequence[float], mapping: AxisMapping | None, low: float, what: str) -> float:
        if mapping is None:
            return 0.0
        if mapping.index >= len(axes):
            raise JoyMappingError(f"profile '{self.profile.name}': {what} is axis {mapping.index}, "
                                  f"but the Joy message has {len(axes)} axes")
        a = float(axes[mapping.index])
        if mapping.wait_until_moved and mapping.index not in self._moved:
            if a == 0.0:
                return 0.0
            self._moved.add(mapping.index)
        if a != a:  # NaN from a broken driver: at rest
            return 0.0
        return mapping.value(a, low, 1.0)

    def _pressed(self, buttons: Sequence[int], index: int | None, what: str) -> bool:
        if index is None:
            return False
        if index >= len(buttons):
            raise JoyMappingError(f"profile '{self.profile.name}': {what} is button {index}, "
                                  f"but the Joy message has {len(buttons)} buttons")
        return bool(buttons[index])

    def _edge(self, buttons: Sequence[int], index: int | None, what: str) -> bool:
        now = self._pressed(buttons, index, what)
        before = index is not None and index < len(self._buttons) and bool(self._buttons[index])
        return now and not before

    def update(self, axes: Sequence[float], buttons: Sequence[int]) -> PedalCommand:
        p = self.profile
        if p.single_pedal is not None:
            lever = self._axis(axes, p.single_pedal, -1.0, "single_pedal")
            throttle, brake = single_pedal(lever, p.single_pedal_dead_zone)
        else:
            throttle = self._axis(axes, p.throttle, 0.0, "throttle")
            brake = self._axis(axes, p.brake, 0.0, "brake")
        if p.deadman_button is not None and not self._pressed(buttons, p.deadman_button, "deadman"):
            throttle = 0.0
        if self._edge(buttons, p.neutral_button, "neutral_button"):
            self.gear = 0
        elif self._edge(buttons, p.gear_up_button, "gear_up_button"):
            self.gear = min(self.gear + 1, p.max_gear)
        elif self._edge(buttons, p.gear_down_button, "gear_down_button"):
            self.gear = max(self.gear - 1, 1) if self.gear > 0 else 0
        self._buttons = tuple(int(b) for b in buttons)
        return PedalCommand(throttle=throttle, brake=brake, gear=self.gear)
