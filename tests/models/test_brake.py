"""Brake (§5.4): capacity β T_brake,max with the pedal clamped."""

import pytest

from eco_sim.models.brake import BrakeBlock, brake_torque_capacity_nm


@pytest.mark.parametrize("pedal, expected", [(-0.5, 0.0), (0.0, 0.0), (0.25, 250.0), (1.0, 1000.0),
                                             (1.3, 1000.0)])
def test_capacity(pedal, expected):
    assert brake_torque_capacity_nm(pedal, 1000.0) == expected
    assert BrakeBlock("brake", 1000.0).output((pedal,)) == (expected,)


def test_negative_peak_rejected():
    with pytest.raises(ValueError, match="peak brake torque"):
        BrakeBlock("brake", -1.0)
    assert BrakeBlock("brake", 0.0).output((1.0,)) == (0.0,)
