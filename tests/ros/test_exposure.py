"""Exposure and footprint: by default every socket of a running sim that DDS reads is bound to the
loopback interface (ECO_SIM_NETWORK=1 opens the network), and a run's ROS log goes where
ROS_LOG_DIR says, not to ~/.ros/log.

Sockets are listed from /proc (the process's socket inodes matched in /proc/net/udp): no tool, no
mock, the kernel's own table.
"""

import os
import socket
import struct
import subprocess
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.skipif(not Path("/proc/net/udp").exists(), reason="Linux /proc needed")


def udp_sockets(pid: int) -> dict:
    """{inode: (address, port, rx_queue bytes)} of the IPv4 UDP sockets of process ``pid``."""
    inodes = set()
    for fd in os.listdir(f"/proc/{pid}/fd"):
        try:
            target = os.readlink(f"/proc/{pid}/fd/{fd}")
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(target[8:-1])
    out = {}
    with open("/proc/net/udp") as f:
        next(f)
        for line in f:
            p = line.split()
            if p[9] in inodes:
                addr, port = p[1].split(":")
                rx = int(p[4].split(":")[1], 16)
                out[p[9]] = (socket.inet_ntoa(struct.pack("<I", int(addr, 16))), int(port, 16), rx)
    return out


def external_address() -> str | None:
    """An address of this machine that is not loopback (None: there is none)."""
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        s.connect(("192.0.2.1", 9))       # TEST-NET: no packet is sent by a UDP connect
        addr = s.getsockname()[0]
    except OSError:
        return None
    finally:
        s.close()
    return None if addr.startswith("127.") else addr


def running_sim_sockets(rt, env_overrides=None):
    env = rt.env()
    env.update(env_overrides or {})
    proc = subprocess.Popen([os.sys.executable, "-m", "eco_sim.executor.cli", "--config",
                             str(rt.CONFIG), "--scenario", str(rt.SHORT), "--paused", "--duration",
                             "0"], env=env, cwd=rt.REPO, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    try:
        deadline = time.monotonic() + 60
        socks = {}
        while time.monotonic() < deadline and proc.poll() is None:
            socks = udp_sockets(proc.pid)
            if len(socks) >= 4:           # the participant is up (its ports are bound)
                time.sleep(1.0)
                return proc, udp_sockets(proc.pid)
            time.sleep(0.2)
        pytest.fail(f"the sim opened no DDS sockets: {socks}")
    except BaseException:
        rt.stop(proc)
        raise


def test_by_default_dds_listens_on_loopback_only(rt):
    domain = int(os.environ["ROS_DOMAIN_ID"])
    base = 7400 + 250 * domain                  # RTPS well-known ports of the domain
    proc, socks = running_sim_sockets(rt)
    try:
        outside = {i: s for i, s in socks.items() if not s[0].startswith("127.")}
        # Every socket on a port of the domain (discovery, user traffic) is on loopback.
        assert all(not base <= s[1] < base + 250 for s in outside.values()), socks
        assert any(s[0] == "127.0.0.1" and base <= s[1] < base + 250 for s in socks.values())
        # What remains outside loopback are Fast DDS's send-only sockets (rmw_fastrtps's
        # LOCALHOST mode adds an any-address locator): a datagram sent to one is never read.
        probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        for addr, port, _ in outside.values():
            probe.sendto(b"eco-sim exposure probe", (external_address() if addr == "0.0.0.0"
                                                     else addr, port))
        probe.close()
        time.sleep(0.5)
        after = udp_sockets(proc.pid)
        assert all(after[i][2] > 0 for i in outside if i in after), (outside, after)
    finally:
        rt.stop(proc)


@pytest.mark.skipif(external_address() is None, reason="no network interface but loopback")
def test_eco_sim_network_1_switches_the_network_on(rt):
    env_sh = rt.REPO / "env.sh"
    if not env_sh.is_file():
        pytest.skip("env.sh is written by make setup")
    out = subprocess.run(["bash", "-c", 'ECO_SIM_NETWORK=1 source "$0" && echo '
                          '"$FASTRTPS_DEFAULT_PROFILES_FILE $ROS_AUTOMATIC_DISCOVERY_RANGE"',
                          str(env_sh)], capture_output=True, text=True, check=True,
                         env=rt.env()).stdout.split()
    assert out[0].endswith("config/dds/fastdds_profiles_network.xml") and out[1] == "SUBNET"
    local = subprocess.run(["bash", "-c", 'ECO_SIM_NETWORK=0 source "$0" && echo '
                            '"$FASTRTPS_DEFAULT_PROFILES_FILE $ROS_AUTOMATIC_DISCOVERY_RANGE"',
                            str(env_sh)], capture_output=True, text=True, check=True,
                           env=rt.env()).stdout.split()
    assert local[0].endswith("config/dds/fastdds_profiles.xml") and local[1] == "LOCALHOST"
    proc, socks = running_sim_sockets(rt, {"FASTRTPS_DEFAULT_PROFILES_FILE": out[0],
                                           "ROS_AUTOMATIC_DISCOVERY_RANGE": out[1]})
    rt.stop(proc)
    domain = int(os.environ["ROS_DOMAIN_ID"])
    base = 7400 + 250 * domain
    assert any(s[0] == "0.0.0.0" and base <= s[1] < base + 250 for s in socks.values()), socks


def test_a_run_writes_its_ros_log_where_ros_log_dir_says(rt, tmp_path):
    logs = tmp_path / "ros_log"
    env = rt.env()
    env["ROS_LOG_DIR"] = str(logs)
    started = time.time() - 1.0                # file times: a second's grace for coarse clocks
    proc = subprocess.Popen([os.sys.executable, "-m", "eco_sim.executor.cli", "--config",
                             str(rt.CONFIG), "--scenario", str(rt.SHORT), "--duration", "0.1"],
                            env=env, cwd=rt.REPO, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    code, out = rt.finish(proc, 120)
    assert code == 0, out
    # ROS names a process's log file <executable>_<pid>_<time>.log
    assert list(logs.glob(f"*_{proc.pid}_*.log")), "the sim's ROS log file"
    assert f"ROS log: {logs}" in out                         # the sim says where it writes
    # ~/.ros/log may hold an older file of a process that had the same PID: only files written
    # since this run started count
    home_logs = Path.home() / ".ros" / "log"
    assert not [f for f in home_logs.glob(f"*_{proc.pid}_*.log") if f.stat().st_mtime >= started]


def test_the_test_session_keeps_ros_logs_out_of_the_home_folder():
    """tests/conftest.py points ROS_LOG_DIR (and TMPDIR) of everything the tests start at a
    folder of the session, removed at its end."""
    assert not os.environ["ROS_LOG_DIR"].startswith(str(Path.home() / ".ros"))
    assert Path(os.environ["ROS_LOG_DIR"]).is_dir()
    assert "eco-test-session-" in os.environ["TMPDIR"]
