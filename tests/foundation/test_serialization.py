"""CDR serialisation (rclpy.serialization, Fast DDS type support) of every eco_msgs type."""

from rclpy.serialization import deserialize_message, serialize_message


def test_cdr_round_trip_with_non_default_values(fill, interface):
    label, cls = interface
    msg = fill(cls())
    data = serialize_message(msg)
    back = deserialize_message(data, cls)
    assert back == msg
    if cls.get_fields_and_field_types():  # ResetSim's request is empty
        assert msg != cls(), f"{label}: filler left the message at its defaults"
        # The bytes carry the values: a default message serialises differently.
        assert data != serialize_message(cls())


def test_filler_sets_nested_fields(fill):
    from eco_msgs.msg import RoadState

    msg = fill(RoadState())
    assert msg.header.stamp.nanosec >= 999_999_000
    assert msg.header.frame_id.startswith("eco-frame_id")
    assert msg.point.x != 0.0 and msg.point.z != 0.0


def test_values_survive_exactly():
    from eco_msgs.msg import Dashboard

    msg = Dashboard(step=2**64 - 1, gear=-128, speed_m_s=1.0 / 3.0, instant_mpg=float("inf"))
    back = deserialize_message(serialize_message(msg), Dashboard)
    assert (back.step, back.gear, back.speed_m_s, back.instant_mpg) == (
        2**64 - 1, -128, 1.0 / 3.0, float("inf"))
