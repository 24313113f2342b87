"""The recorder's step ordering holds a step open for messages DDS repeats (wall-time lag), so a
repeated message still lands in its step's place; one later than the lag is written and counted."""

from builtin_interfaces.msg import Time
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock

from eco_driver.bag.reader import read_bag
from eco_driver.bag.recording import StepOrderedRecorder
from eco_driver.bag.writer import BagWriter

STEP_NS = 1_000_000


class FakeWall:
    """A wall clock the test moves by hand (the ordering rule reads it; nothing sleeps)."""

    def __init__(self):
        self.t_s = 100.0

    def __call__(self):
        return self.t_s


def _clock_at(step: int) -> bytes:
    t_ns = step * STEP_NS
    return serialize_message(Clock(clock=Time(sec=t_ns // 10**9, nanosec=t_ns % 10**9)))


def _record(tmp_path, name, late_after_s):
    wall = FakeWall()
    w = BagWriter(tmp_path / name)
    rec = StepOrderedRecorder(w, step_ns=STEP_NS, lag_steps=10, lag_wall_s=4.0, wall_clock=wall)
    rec.add_topic("/a", "rosgraph_msgs/msg/Clock")
    rec.add_topic("/b", "rosgraph_msgs/msg/Clock")
    for k in range(0, 100):                 # /a for steps 0..99 at 0.01 s of wall time each
        rec.add("/a", _clock_at(k))
        wall.t_s += 0.01
    wall.t_s += late_after_s - 1.0          # /b of step 0 is repeated late_after_s after /a of
    rec.add("/a", _clock_at(100))           # step 1, just after /a of step 100
    rec.add("/b", _clock_at(0))
    rec.flush()
    w.close()
    return rec, [(t, step) for t, _, step, _ in read_bag(tmp_path / name).messages]


def test_a_message_repeated_within_the_wall_lag_is_written_in_its_step(tmp_path):
    rec, order = _record(tmp_path, "within", late_after_s=3.0)
    assert order[:3] == [("/a", 0), ("/b", 0), ("/a", 1)]
    assert [s for _, s in order] == sorted(s for _, s in order)
    assert rec.late_messages == 0


def test_a_message_later_than_the_wall_lag_is_written_and_counted(tmp_path):
    rec, order = _record(tmp_path, "late", late_after_s=6.0)
    assert ("/b", 0) in order and order.index(("/b", 0)) > order.index(("/a", 1))
    assert rec.late_messages == 1
    assert len(order) == 102                # nothing lost


def test_a_step_waits_for_the_sim_to_move_past_it_not_for_its_first_message(tmp_path):
    """The recorder files its own configuration under step 0 when it starts, maybe long before the
    sim: step 0 must still stay open for the sim's own step-0 messages repeated by DDS."""
    wall = FakeWall()
    w = BagWriter(tmp_path / "start")
    rec = StepOrderedRecorder(w, step_ns=STEP_NS, lag_steps=10, lag_wall_s=4.0, wall_clock=wall)
    rec.add_topic("/a", "rosgraph_msgs/msg/Clock")
    rec.add_topic("/b", "rosgraph_msgs/msg/Clock")
    rec.add("/b", _clock_at(0))             # at start
    wall.t_s += 10.0                        # the sim comes 10 s later
    for k in range(0, 50):
        rec.add("/a", _clock_at(k))
        wall.t_s += 0.01
    wall.t_s += 3.0                         # the repeat of a step-0 message, 3 s after step 1
    rec.add("/b", _clock_at(0))
    rec.flush()
    w.close()
    order = [(t, step) for t, _, step, _ in read_bag(tmp_path / "start").messages]
    assert order[:4] == [("/a", 0), ("/b", 0), ("/b", 0), ("/a", 1)]
    assert rec.late_messages == 0


def test_a_demand_claiming_a_step_far_ahead_of_the_sim_is_filed_where_it_arrived(tmp_path):
    """A PedalDemand with step 2^64 - 1 (a hijack attempt) is the sender's word: it is filed under
    the newest sim step seen, so the bag's steps and `eco-bag info` stay those of the sim."""
    from eco_msgs.msg import PedalDemand

    w = BagWriter(tmp_path / "hijack")
    rec = StepOrderedRecorder(w, step_ns=STEP_NS, lag_steps=10, lag_wall_s=0.0, wall_clock=FakeWall())
    rec.add_topic("/clock", "rosgraph_msgs/msg/Clock")
    rec.add_topic("/driver/pedal_demand", "eco_msgs/msg/PedalDemand")
    for k in range(0, 50):
        rec.add("/clock", _clock_at(k))
    genuine, hijack = PedalDemand(), PedalDemand()
    genuine.step, genuine.header.stamp.nanosec = 52, 52 * STEP_NS      # within the lag: as claimed
    hijack.step, hijack.throttle = 2**64 - 1, 1.0
    rec.add("/driver/pedal_demand", serialize_message(genuine))
    rec.add("/driver/pedal_demand", serialize_message(hijack))
    rec.flush()
    w.close()
    demands = [(step, log_ns) for t, log_ns, step, _ in read_bag(tmp_path / "hijack").messages
               if t == "/driver/pedal_demand"]
    assert demands == [(52, 52 * STEP_NS), (52, 49 * STEP_NS)]


def _record_with_a_late_topic(tmp_path, name, b_after_s, match_wait_s=30.0):
    """/a for steps 0..199 over 2 s of wall time; /b's first messages (steps 0..) only after
    ``b_after_s``, as when DDS matched the recorder's /b reader late: /b is expected."""
    wall = FakeWall()
    w = BagWriter(tmp_path / name)
    rec = StepOrderedRecorder(w, step_ns=STEP_NS, lag_steps=10, lag_wall_s=4.0, wall_clock=wall,
                              expected_topics=["/a", "/b"], match_wait_s=match_wait_s)
    rec.add_topic("/a", "rosgraph_msgs/msg/Clock")
    rec.add_topic("/b", "rosgraph_msgs/msg/Clock")
    for k in range(200):
        rec.add("/a", _clock_at(k))
        wall.t_s += 0.01
    wall.t_s += b_after_s - 2.0
    rec.add("/a", _clock_at(200))
    written_before_b = rec.flushed_through
    for k in range(201):
        rec.add("/b", _clock_at(k))
    rec.flush()
    w.close()
    return rec, written_before_b, [(t, step) for t, _, step, _ in read_bag(tmp_path / name).messages]


def test_no_step_is_written_until_every_expected_topic_has_delivered(tmp_path):
    """/b 10 s late (beyond the 4 s lag): before, its first steps were written late, after /a's
    later steps, and two recordings of one run differed; now every step waits for /b."""
    rec, written_before_b, order = _record_with_a_late_topic(tmp_path, "held", b_after_s=10.0)
    assert written_before_b == -1                  # nothing written while /b was missing
    assert [s for _, s in order] == sorted(s for _, s in order)
    assert order[:3] == [("/a", 0), ("/b", 0), ("/a", 1)]
    assert rec.late_messages == 0 and len(order) == 402
    assert not rec.gave_up_waiting


def test_a_topic_that_never_comes_is_waited_for_match_wait_s_at_most(tmp_path):
    rec, written_before_b, order = _record_with_a_late_topic(tmp_path, "gave_up", b_after_s=40.0,
                                                             match_wait_s=30.0)
    assert rec.gave_up_waiting
    assert written_before_b >= 0                   # written without /b after 30 s
    assert rec.late_messages > 0 and len(order) == 402     # /b's late steps written, none lost
