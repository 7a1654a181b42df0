#!/usr/bin/env python3
"""tools/bench/bench.py's sixth-stop measurements run against this build (issue 15):
section 3's relay chain (ms-lcm-ping through relays to a pong) and section 1's
bench_cold_calls table. Their numbers are the bench's business; this checks that the chain
passes every message and that the tables parse, so a broken relay role or a changed output
format fails here instead of printing nothing in the next benchmark.

Run by ctest with MS_BUILD_DIR=<build>."""
import argparse
import os
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "tools", "bench"))

import bench  # noqa: E402


def make_bench(out):
    a = argparse.Namespace(build=os.environ["MS_BUILD_DIR"], out=out, quick=True, repeat=1,
                           keep_logs=False)
    return bench.Bench(a)


class BenchSections(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory(prefix="ms-bench-test-")
        self.b = make_bench(self.tmp.name)

    def tearDown(self):
        self.b.procs.stop_all()
        self.tmp.cleanup()

    def test_relay_chain_passes_every_message(self):
        c = self.b.relay_chain("chain", 4, 200.0, 40)
        self.assertIsNotNone(c, "no result line from ms-lcm-ping ping")
        self.assertEqual(c["loss_pct"], 0.0)
        self.assertGreater(c["p50_us"], 0.0)
        self.assertGreaterEqual(c["p99_us"], c["p50_us"])
        self.assertEqual(self.b.procs.procs, [], "relays and pong are stopped")

    def test_cold_calls_table(self):
        rows = self.b.cold_calls(count=5)
        names = [r["call"] for r in rows]
        self.assertEqual(len(rows), 4, rows)
        self.assertIn("ms::auth::hmac (keyed context), 131 B", names)
        for r in rows:
            self.assertGreater(r["cold_p50_us"], 0.0, r)
            self.assertGreater(r["hot_p50_us"], 0.0, r)


if __name__ == "__main__":
    unittest.main()
