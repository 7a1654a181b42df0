#!/usr/bin/env python3
"""tools/bench/bench.py reads logs with the lcm-gen --python types (issue 16): a STATE's
utime and an ACTUATION's ref_utime come from robot_state_t / actuation_t, and a message of
another type on those channels is skipped. The byte-offset reader it replaces took bytes
8..16 of anything on <robot>.STATE as a utime, so the foreign message below became a tick.

Run by ctest with PYTHONPATH=<build>/lcmtypes/python (the generated package)."""
import os
import struct
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "tools", "bench"))

import bench  # noqa: E402
import motionstack  # noqa: E402

SYNC = 0xEDA1DA01


def event(seq, ts, channel, data):
    ch = channel.encode()
    return struct.pack(">IqqII", SYNC, seq, ts, len(ch), len(data)) + ch + data


class BenchDecodesWithTheGeneratedTypes(unittest.TestCase):
    def write_log(self, events):
        fd, path = tempfile.mkstemp(suffix=".lcm")
        with os.fdopen(fd, "wb") as f:
            for i, (ts, ch, data) in enumerate(events):
                f.write(event(i, ts, ch, data))
        self.addCleanup(os.remove, path)
        return path

    def test_state_and_actuation_times(self):
        ev = []
        for k in range(3):
            s = motionstack.robot_state_t()
            s.utime = 20000 * (k + 1)
            s.robot = "r1"
            ev.append((1000 + 10 * k, "r1.STATE", s.encode()))
            a = motionstack.actuation_t()
            a.utime = 999  # not the tick: the reference is ref_utime
            a.ref_utime = s.utime
            a.robot = "r1"
            ev.append((1005 + 10 * k, "r1.ACTUATION", a.encode()))
        # A foreign message on r1.STATE (a task_t): skipped, not read as a tick.
        t = motionstack.task_t()
        t.utime = 5
        ev.append((2000, "r1.STATE", t.encode()))
        # A truncated STATE: skipped.
        ev.append((2001, "r1.STATE", ev[0][2][:20]))
        st, act = bench.tick_times(self.write_log(ev), ["r1"], motionstack)
        self.assertEqual(st["r1"], {20000: 1000, 40000: 1010, 60000: 1020})
        self.assertEqual(act["r1"], {20000: 1005, 40000: 1015, 60000: 1025})
        self.assertEqual(bench.latencies_us(st["r1"], act["r1"]), [5, 5, 5])

    def test_no_byte_offsets_left(self):
        # Every Python script under tools/ that reads a log decodes messages through the
        # generated types: none unpacks a message field at a fixed offset.
        tools = os.path.join(HERE, "..", "..", "tools")
        for root, _dirs, files in os.walk(tools):
            for n in files:
                p = os.path.join(root, n)
                with open(p, "rb") as f:
                    head = f.read(200)
                if not (n.endswith(".py") or b"python" in head.split(b"\n")[0]):
                    continue
                text = open(p, encoding="utf-8", errors="replace").read()
                self.assertNotIn('struct.unpack(">q"', text, p)
                self.assertNotIn("data[off:", text, p)


if __name__ == "__main__":
    unittest.main()
