"""Control authority under a command flood, over real DDS (issue 15).

rig_node (realtime, scene rig_bolted) in a subprocess; the holder (the test client) commands a
slow 5 mm sine at 25 Hz; a second process (flood.py, its own participant and gid) floods
rig/post_commands with 30 mm at up to 10 kHz for 10 s, at most 100 000 messages, localhost
only, in this run's ROS domain. The posts must never take the flood's value, every command of
the holder must be served (counted `accepted`), the authority must not change hands and the
watchdog must not trip; the flood must be counted as `rejected_authority`.
"""
import json
import math
import signal
import subprocess
import sys
import threading
import time
import warnings
from pathlib import Path

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import Trigger

from msg_adapters.diagnostics import status_values
from msg_adapters.joint_state import arrays_from_joint_state
from msg_adapters.post_commands import msg_from_post_z

from rig_dds import Client, NodeProcess, isolate_environment

POSTS = [f"post_{s}{i}" for s in "LR" for i in range(1, 7)]
FLOOD_M = 0.03           # the flood's value; the holder stays within +-5 mm
HOLDER_M, HOLDER_HZ, HOLDER_RATE = 0.005, 0.5, 25.0
FLOOD_HZ, FLOOD_MAX, FLOOD_S = 10_000.0, 100_000, 10.0
STARTUP_S = 180.0
DEPTH = 10_000        # rig_node's command reader history (nodes/_common.py COMMAND_READER_QOS)


@pytest.mark.dds


def readers_of_a_running_rig(c, proc):
    """The client's readers of the rig's post states and diagnostics, matched, once the node
    answers ~/reset (AssertionError with its log if it does not come up)."""
    posts = c.subscribe(JointState, "rig/post_states")
    diag = c.subscribe(DiagnosticArray, "/diagnostics")
    try:
        c.call(Trigger, "/rig_node/reset", Trigger.Request(), timeout=STARTUP_S)
    except TimeoutError:
        raise AssertionError("rig_node did not come up:\n" + proc.log())
    assert posts.wait_matched() and diag.wait_matched(), proc.log()
    return posts, diag

def start_holder(cmd, sent, stop):
    """The holder: a HOLDER_HZ sine of HOLDER_M on every post, published at HOLDER_RATE on
    `cmd` until `stop` is set; each command's time is appended to `sent`."""
    def holder():
        t0, k = time.monotonic(), 0
        while not stop.is_set():
            t = k / HOLDER_RATE
            cmd.publish(msg_from_post_z(np.full(12, HOLDER_M * math.sin(2 * math.pi * HOLDER_HZ * t))))
            sent.append(t)
            k += 1
            time.sleep(max(0.0, t0 + k / HOLDER_RATE - time.monotonic()))

    th = threading.Thread(target=holder, daemon=True)
    th.start()
    return th


def flood_beside_holder(cmd, diag, n_max, seconds, *flood_args):
    """The holder publishing on `cmd` while a second process floods rig/post_commands with at
    most n_max messages for `seconds` (flood.py); returns (the holder's command times, the
    flood's report, the node's diagnostics after it)."""
    sent, stop = [], threading.Event()
    th = start_holder(cmd, sent, stop)
    flood = subprocess.run([sys.executable, str(Path(__file__).with_name("flood.py")), "rig/post_commands",
                            str(FLOOD_HZ), str(n_max), str(seconds), str(FLOOD_M), *flood_args],
                           env=isolate_environment(), capture_output=True, text=True, timeout=60)
    stop.set()
    th.join(2.0)
    assert flood.returncode == 0, flood.stderr
    res = json.loads(flood.stdout.strip().splitlines()[-1])
    time.sleep(0.5)
    after = status_values(diag.wait_for(lambda m: True, 5.0, after=len(diag.msgs())).status[0])
    return sent, res, after

def test_a_flood_from_a_second_process_never_takes_the_posts(tmp_path):
    # rig_bolted (no contact, RTF about 38 offline): the node's time goes to ROS, so the flood's
    # share shows, and realtime holds on a loaded 2-core machine. command_timeout_s 1 s: at
    # load 12 on 2 cores a process can be starved for several hundred ms, which is the
    # machine, not the flood (the default 0.5 s is 12 periods of the holder's 25 Hz)
    proc = NodeProcess({"mode": "realtime", "scene": "rig_bolted", "command_timeout_s": 1.0,
                        "diagnostics_rate_hz": 5.0},
                       tmp_path / "rig_node.log")
    c = Client("flood_holder")
    try:
        cmd = c.publisher(Float64MultiArray, "rig/post_commands")
        posts, diag = readers_of_a_running_rig(c, proc)
        assert c.wait_matched(cmd)
        cmd.publish(msg_from_post_z(np.zeros(12)))  # the holder takes the posts
        m = diag.wait_for(lambda m: status_values(m.status[0])["command_holder"] != "none", 5.0)
        assert m is not None, proc.log()[-2000:]
        before = status_values(diag.wait_for(lambda m: True, 5.0, after=len(diag.msgs())).status[0])

        sent, res, after = flood_beside_holder(cmd, diag, FLOOD_MAX, FLOOD_S)

        z = np.array([arrays_from_joint_state(m, POSTS)[0] for m in posts.msgs()])
        rejected = int(after["rejected_authority"]) - int(before["rejected_authority"])
        print(f"flood: {res['sent']} messages in {res['seconds']:.1f} s; rejected_authority {rejected}; "
              f"holder sent {len(sent)}, accepted {int(after['accepted']) - int(before['accepted'])}; "
              f"coalesced {int(after['coalesced']) - int(before['coalesced'])}, overruns "
              f"{int(after['overruns']) - int(before['overruns'])}, lost {float(after['lost_time_s']):.3f} s, "
              f"sim/wall {float(after['rtf_1s']):.2f}, largest batch {after['max_batch']}, peak {np.max(np.abs(z)) * 1e3:.3f} mm")
        assert res["sent"] >= 10_000, "the flood did not flood"   # whatever this machine manages
        # never the flood's value (30 mm), nor beyond the holder's own 5 mm sine: in realtime the
        # timeline's commands bound the shaper (RigConsole, test/rig/test_console.py: a stalled
        # holder's catch-up burst once carried the posts to 6.2 mm here). rig_bolted's posts
        # are ideal, driven to the shaped command exactly (|post_z - command| about 1e-19 m
        # measured); 1e-9 m is rounding with room
        assert np.max(np.abs(z)) <= HOLDER_M + 1e-9, f"peak {np.max(np.abs(z)) * 1e3:.4f} mm"
        assert after["command_holder"] == before["command_holder"]
        assert int(after["handovers"]) == int(before["handovers"])
        assert after["watchdog"] == "ok" and int(after["overruns"]) >= 0
        assert not any(status_values(m.status[0])["watchdog"] == "tripped" for m in diag.msgs())
        # every command of the holder served (reliable, 10 000-deep reader taken every sample):
        # accepted, or superseded by a later one of the same sample (counted `coalesced`; only
        # when a stall of the loaded machine put several into one batch and one sample)
        accepted = int(after["accepted"]) - int(before["accepted"])
        coalesced = int(after["coalesced"]) - int(before["coalesced"])
        assert len(sent) - coalesced <= accepted <= len(sent)
        assert rejected <= res["sent"]
        max_batch = int(after["max_batch"])
        if max_batch < DEPTH:
            # no backlog reached the reader's history depth, so DDS dropped none: the flood is
            # refused as it is taken (messages still in flight when the flood process exits are
            # not; 10 %: about 1 s of flood). (How many of the holder's commands a stall packs
            # into one sample, `coalesced`, depends on the stalls: by design, RigConsole
            # .command_time compresses a backlog evenly; every one is served, checked above.)
            assert 0.9 * res["sent"] <= rejected
        else:
            # a node starved by this machine took a backlog as deep as its reader's history (1 s
            # of this flood), so DDS may have dropped the oldest messages before they could be
            # counted; what must hold then is checked above (no handover, the posts never the
            # flood's, the holder's commands served)
            warnings.warn(f"flood test: rig_node took a backlog of {max_batch} messages at once "
                          f"(history depth {DEPTH}); the counts were not checked")
    finally:
        c.close()
        assert proc.stop(signal.SIGINT) == 0, proc.log()[-2000:]


@pytest.mark.dds
def test_a_lease_keeps_a_flood_on_the_shared_topic_out_of_the_node(tmp_path):
    # ~/acquire: the holder commands on a topic of its own; the node then does not read the
    # shared rig/post_commands at all, so a 10 kHz flood there never reaches it (not even as
    # rejected messages); ~/release reads the shared topic again
    proc = NodeProcess({"mode": "realtime", "scene": "rig_bolted", "command_timeout_s": 1.0,
                        "diagnostics_rate_hz": 5.0, "lease_s": 3.0}, tmp_path / "rig_node.log")
    c = Client("lease_holder")
    try:
        posts, diag = readers_of_a_running_rig(c, proc)
        res = c.call(Trigger, "/rig_node/acquire", Trigger.Request())
        assert res.success and res.message == "/rig/post_commands/lease_1", res.message
        assert not c.call(Trigger, "/rig_node/acquire", Trigger.Request()).success   # one at a time
        cmd = c.publisher(Float64MultiArray, res.message)
        assert c.wait_matched(cmd)
        cmd.publish(msg_from_post_z(np.zeros(12)))
        m = diag.wait_for(lambda m: status_values(m.status[0])["command_holder"] != "none", 5.0)
        assert m is not None, proc.log()[-2000:]
        before = status_values(diag.wait_for(lambda m: True, 5.0, after=len(diag.msgs())).status[0])
        assert before["lease"] == "lease_1"
        sent, res, after = flood_beside_holder(cmd, diag, FLOOD_MAX // 2, FLOOD_S / 2, "nowait")
        z = np.array([arrays_from_joint_state(m, POSTS)[0] for m in posts.msgs()])
        print(f"lease: flood {res['sent']} messages on the shared topic, rejected_authority "
              f"{int(after['rejected_authority']) - int(before['rejected_authority'])}; holder sent {len(sent)}, "
              f"accepted {int(after['accepted']) - int(before['accepted'])}, peak {np.max(np.abs(z)) * 1e3:.3f} mm")
        assert res["sent"] >= 10_000, "the flood did not flood"
        assert np.max(np.abs(z)) <= HOLDER_M + 1e-9       # as in the test above
        assert after["command_holder"] == before["command_holder"] and after["lease"] == "lease_1"
        assert int(after["handovers"]) == int(before["handovers"])
        assert not any(status_values(m.status[0])["watchdog"] == "tripped" for m in diag.msgs())
        # the flood never reached the node: not one of its messages was taken to be refused
        assert int(after["rejected_total"]) == int(before["rejected_total"])
        accepted = int(after["accepted"]) - int(before["accepted"])
        coalesced = int(after["coalesced"]) - int(before["coalesced"])
        assert len(sent) - coalesced <= accepted <= len(sent)

        ok = c.call(Trigger, "/rig_node/release", Trigger.Request())
        assert ok.success and "released" in ok.message
        other = c.publisher(Float64MultiArray, "rig/post_commands", separate_node="after_lease")
        assert c.wait_matched(other)                   # the shared topic is read again
        n0 = len(posts.msgs())
        end = time.monotonic() + 10.0
        while time.monotonic() < end:
            other.publish(msg_from_post_z(np.full(12, 0.002)))
            if posts.wait_for(lambda m: abs(arrays_from_joint_state(m, POSTS)[0][0] - 0.002) < 1e-6, 0.1,
                              after=n0):
                break
        else:
            raise AssertionError("the shared topic was not read after ~/release:\n" + proc.log()[-2000:])
        final = status_values(diag.wait_for(lambda m: True, 5.0, after=len(diag.msgs())).status[0])
        assert final["lease"] == "none" and "released" in final["last_lease_end"]
    finally:
        c.close()
        assert proc.stop(signal.SIGINT) == 0, proc.log()[-2000:]
