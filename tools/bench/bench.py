#!/usr/bin/env python3
"""motionstack whole-system benchmark (not a test: nothing asserts on wall time).

Measures in one run and prints ratios:
  1. transport anchor: ms-lcm-ping one-hop p50/p99 (100 B, 10 kB, 1 MB), max lossless rate
  2. bare ms-sim lock-step (trivial responder ms-sim-responder) vs the full stack
     (ms-scenario) on omni_intercept, diffdrive_six_obstacles_1, cart_task1
  3. sensor-to-actuation latency per tick in real-time mode (omni_intercept, --realtime 1)
  4. per-module compute per tick (the module Google Benchmark executables)
  5. lock-step real-time factor vs number of diffdrive robots (1, 2, 4)
  6. per-robot-tick cost vs number of omni robots (1, 4, 10; omni_team_10's robots, each its
     own stack)
Usage: tools/bench/run [--build DIR] [--out DIR] [--quick] [--keep] [--only SECTIONS]
"""
import argparse
import datetime
import json
import math
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import time

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
SRC = os.path.abspath(os.path.join(HERE, "..", ".."))

# LCM hops on the critical path STATE -> ... -> ACTUATION -> sim, counted from the launch
# files (robots/*/stack.yaml) and the modules' subscriptions (see README.md).
HOPS = {
    # STATE+BALL_DETECTION -> ball_estimator, BALL_STATE -> intercept, CMD_INTERCEPT ->
    # arbiter, ACTUATION -> sim. (range_fusion: STATE+SCAN -> OBSTACLES -> intercept runs in
    # parallel, also 2 hops deep; posture is IDLE, the select-mode arbiter waits only for
    # the active controller.)
    "omni_intercept": {"small": 4, "large": 0, "procs": 5},
    # STATE+RANGES3 -> range_fusion, RANGES3_FUSED -> adaptive_nav, CMD_ADAPTIVE_NAV ->
    # arbiter, ACTUATION -> sim.
    "diffdrive_six_obstacles_1": {"small": 4, "large": 0, "procs": 3},
    # IMAGE+DEPTH (0.9 + 0.6 MB) -> vision, FEATURES -> visual_servo / o2a (o2a also
    # CLOSEST_OBSTACLE from range_fusion sonar, parallel), CMD_VISUAL_SERVO + CMD_O2A ->
    # arbiter (blend), ACTUATION -> sim: 3 small hops + 1 image hop (counted at the 1 MB p50).
    "cart_task1": {"small": 3, "large": 1, "procs": 5},
}

LCM_SYNC = 0xEDA1DA01


def log(msg):
    print(msg, flush=True)


def lcm_url():
    # The base of a 64-port block (motionstack places each robot's channels on their own
    # ports above the base: modules/common/include/ms/lcm_url.h), above the ephemeral range.
    port = 61056 + (os.getpid() % 69) * 64
    return "udpm://239.255.76.67:%d?ttl=0&recv_buf_size=4194304" % port


def pct(v, p):
    if not v:
        return float("nan")
    s = sorted(v)
    i = min(len(s) - 1, int(p * (len(s) - 1) + 0.5))
    return s[i]


def read_log(path, want=lambda ch: True):
    """Yields (timestamp_us, channel, data or None) of an LCM log; data only for wanted
    channels (the others, e.g. images, are skipped without reading)."""
    with open(path, "rb") as f:
        while True:
            hdr = f.read(28)
            if len(hdr) < 28:
                return
            sync, _ev, ts, clen, dlen = struct.unpack(">IqqII", hdr)
            if sync != LCM_SYNC:
                raise RuntimeError("%s: bad sync word" % path)
            ch = f.read(clen).decode()
            if want(ch):
                data = f.read(dlen)
                if len(data) < dlen:
                    return
                yield ts, ch, data
            else:
                f.seek(dlen, 1)


def tick_times(path, robots):
    """Per robot: {utime: STATE receive ts} and {ref_utime: ACTUATION receive ts} (first
    of each), from the logger's event timestamps."""
    st = {r: {} for r in robots}
    act = {r: {} for r in robots}
    chans = {}
    for r in robots:
        chans[r + ".STATE"] = (st[r], 8)
        chans[r + ".ACTUATION"] = (act[r], 16)  # actuation_t: utime, ref_utime
    for ts, ch, data in read_log(path, lambda c: c in chans):
        d, off = chans[ch]
        if len(data) < off + 8:
            continue
        (u,) = struct.unpack(">q", data[off:off + 8])
        d.setdefault(u, ts)
    return st, act


def steady_tick_us(st):
    """Wall µs per control tick between the first and the last STATE in the log (the
    start-up of the processes and the first-instant wait are excluded)."""
    ts = sorted(st.values())
    if len(ts) < 3:
        return float("nan")
    return (ts[-1] - ts[0]) / (len(ts) - 1)


def sim_share_us(st, act):
    """Median over ticks of STATE(t+1) - ACTUATION(t) receive times: the sim's own part of a
    lock-step tick (physics, sensors, encode + publish), as seen by the logger."""
    us = sorted(st)
    v = [st[us[i + 1]] - act[us[i]] for i in range(len(us) - 1) if us[i] in act]
    return pct(v, 0.5)


def latencies_us(st, act):
    return [act[u] - st[u] for u in st if u in act]


class Procs:
    def __init__(self):
        self.procs = []

    def start(self, args, logf, env=None):
        f = open(logf, "w")
        p = subprocess.Popen(args, stdout=f, stderr=subprocess.STDOUT, env=env,
                             start_new_session=True)
        self.procs.append(p)
        return p

    def stop(self, p, timeout=5):
        if p.poll() is None:
            p.terminate()
            try:
                p.wait(timeout)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        if p in self.procs:
            self.procs.remove(p)

    def stop_all(self):
        for p in list(self.procs):
            self.stop(p)


class Bench:
    def __init__(self, a):
        self.a = a
        self.bin = os.path.abspath(os.path.join(a.build, "bin"))
        self.out = a.out
        self.url = lcm_url()
        self.procs = Procs()
        self.env = dict(os.environ, LCM_DEFAULT_URL=self.url)
        self.res = {"date_utc": datetime.datetime.utcnow().strftime("%Y-%m-%d %H:%M UTC"),
                    "load_start": os.getloadavg()}

    def exe(self, name):
        p = os.path.join(self.bin, name)
        if not os.access(p, os.X_OK):
            raise RuntimeError("missing %s (build it: cmake --build %s --target %s)" %
                               (p, self.a.build, name))
        return p

    def run(self, args, logf, timeout=600, check=True):
        with open(logf, "w") as f:
            t0 = time.monotonic()
            p = subprocess.run(args, stdout=f, stderr=subprocess.STDOUT, env=self.env,
                               timeout=timeout)
            wall = time.monotonic() - t0
        if check and p.returncode not in (0, 1):  # 1 = an expect: failed; still measured
            raise RuntimeError("%s exited %d (see %s)" % (args[0], p.returncode, logf))
        return p.returncode, wall

    # ---- 1. transport anchor ---------------------------------------------------------------
    def transport(self):
        log("== 1. transport anchor: ms-lcm-ping (one hop = send -> pong's receive)")
        d = os.path.join(self.out, "ping")
        os.makedirs(d, exist_ok=True)
        pong = self.procs.start([self.exe("ms-lcm-ping"), "pong", "--lcm-url", self.url],
                                os.path.join(d, "pong.log"))
        count = 300 if self.a.quick else 1000
        rc, _ = self.run([self.exe("ms-lcm-ping"), "ping", "--lcm-url", self.url, "--sizes",
                          "100,10000,1000000", "--count", str(count), "--max-rate", "64000"],
                         os.path.join(d, "ping.log"), check=False)
        self.procs.stop(pong)
        text = open(os.path.join(d, "ping.log")).read()
        sizes = {}
        for line in text.splitlines():
            f = line.split()
            if len(f) == 9 and f[0].isdigit():
                sizes[int(f[0])] = {"loss_pct": float(f[3]), "hop_p50_us": float(f[4]),
                                    "hop_p99_us": float(f[5]), "rtt_p50_us": float(f[7])}
        m = re.search(r"max lossless rate \(100 B\): (\d+) Hz", text)
        self.res["ping"] = {"sizes": sizes, "max_lossless_hz": int(m.group(1)) if m else None}
        if rc != 0 or 100 not in sizes:
            raise RuntimeError("ms-lcm-ping failed (see %s/ping.log)" % d)
        for s, v in sorted(sizes.items()):
            log("  %8d B  hop p50 %8.1f us  p99 %8.1f us  loss %.2f %%" %
                (s, v["hop_p50_us"], v["hop_p99_us"], v["loss_pct"]))
        log("  max lossless rate (100 B): %s Hz" % self.res["ping"]["max_lossless_hz"])

    def hop_us(self, key="small"):
        s = self.res["ping"]["sizes"]
        return s[100]["hop_p50_us"] if key == "small" else s[1000000]["hop_p50_us"]

    # ---- full stack via ms-scenario -------------------------------------------------------------
    def scenario(self, yaml_path, tag, realtime=None):
        d = os.path.join(self.out, tag)
        shutil.rmtree(d, ignore_errors=True)
        args = [self.exe("ms-scenario"), yaml_path, "--out", d]
        if realtime:
            args += ["--realtime", str(realtime)]
        rc, wall = self.run(args, os.path.join(self.out, tag + ".log"))
        rep = json.load(open(os.path.join(d, "report.json")))
        return rep, os.path.join(d, "log.lcm")

    # ---- bare sim with the trivial responder (as sim/bench/bench_sim does) ----------------------
    def bare(self, yaml_path, robots, tag, idle=0):
        """idle > 0: that many extra processes on the URL subscribed to nothing the sim
        sends (ms-lcm-ping pong, which listens to PING only): with udpm every socket on the
        group receives every datagram, so this isolates the cost of the stack's mere
        presence on the bus from its computation."""
        d = os.path.join(self.out, tag)
        os.makedirs(d, exist_ok=True)
        idlers = [self.procs.start([self.exe("ms-lcm-ping"), "pong", "--lcm-url", self.url],
                                   os.path.join(d, "idle%d.log" % i)) for i in range(idle)]
        logfile = os.path.join(d, "log.lcm")
        if os.path.exists(logfile):
            os.remove(logfile)
        # the same recorder as ms-scenario, so both runs carry the same logging load
        logger = self.procs.start([self.exe("ms-logger"), logfile, "--lcm-url", self.url] +
                                  self.logger_robots(robots), os.path.join(d, "logger.log"))
        resp = self.procs.start([self.exe("ms-sim-responder"), "--lcm-url", self.url, "--robots"] +
                                robots + ["--vx", "0.3", "--omega", "0.2"],
                                os.path.join(d, "responder.log"))
        time.sleep(0.5)  # subscribed before the sim's first instant
        rc, wall = self.run([self.exe("ms-sim"), yaml_path, "--lockstep", "--lcm-url", self.url],
                            os.path.join(d, "ms-sim.log"), check=False)
        time.sleep(0.3)
        self.procs.stop(resp)
        for p in idlers:
            self.procs.stop(p)
        self.procs.stop(logger)  # last: it drains the bus before exiting
        if rc != 0:
            raise RuntimeError("bare ms-sim exited %d (see %s/ms-sim.log)" % (rc, d))
        return wall, logfile

    def logger_robots(self, robots):
        """--robots R1,R2 for an ms-logger that has it (as ms-scenario passes it), else
        nothing (an older build records every port)."""
        if not hasattr(self, "_logger_has_robots"):
            h = subprocess.run([self.exe("ms-logger"), "--help"], capture_output=True, text=True)
            self._logger_has_robots = "--robots" in (h.stdout + h.stderr)
        return ["--robots", ",".join(robots)] if self._logger_has_robots else []

    @staticmethod
    def bare_yaml(src_yaml, duration, out_path, mutate=None):
        """The scenario with a fixed duration and end: duration (the responder reaches no
        goal), for the bare-sim run of the same world."""
        sc = yaml.safe_load(open(src_yaml))
        if mutate:
            mutate(sc)
        sc["duration_s"] = float(duration)
        sc["end"] = {"type": "duration"}
        sc.pop("expect", None)
        yaml.safe_dump(sc, open(out_path, "w"), sort_keys=False)
        return out_path

    # ---- 2. bare sim vs full stack, lock-step --------------------------------------------------
    def lockstep(self):
        log("\n== 2. lock-step: bare ms-sim + trivial responder vs the full stack (ms-scenario)")
        rows = []
        for name in ["omni_intercept", "diffdrive_six_obstacles_1", "cart_task1"]:
            src = os.path.join(SRC, "sim", "scenarios", name + ".yaml")
            sc = yaml.safe_load(open(src))
            robot = sc["robots"][0]["name"]
            period = float(sc["robots"][0].get("control_period_s", 0.02))
            runs = []
            for k in range(self.a.repeat):
                runs.append(self.lockstep_once(name, src, robot, period, k))
            r = median_row(runs)
            h = r["hops_us"]
            r["best_ratio"] = r["best_full_tick_us"] / (r["best_bare_tick_us"] + h)
            r["best_ratio_steady"] = r["best_full_steady_tick_us"] / (r["best_bare_steady_tick_us"] + h)
            rows.append(r)
            log("  %-26s best of %d: full %.0f us/tick (steady %.0f), bare %.0f (steady %.0f): "
                "ratio %.2f (steady %.2f)" % (name, len(runs), r["best_full_tick_us"],
                                              r["best_full_steady_tick_us"],
                                              r["best_bare_tick_us"],
                                              r["best_bare_steady_tick_us"], r["best_ratio"],
                                              r["best_ratio_steady"]))
            log("  %-26s %4d ticks  full x%.1f RT (%.0f us/tick, steady %.0f)  bare x%.1f RT "
                "(%.0f us/tick, steady %.0f)  hops %.0f us  ratio %.2f (steady %.2f)  "
                "[median of %d; per-run ratios %s]" %
                (name, r["ticks"], r["full_rtf"], r["full_tick_us"], r["full_steady_tick_us"],
                 r["bare_rtf"], r["bare_tick_us"], r["bare_steady_tick_us"], r["hops_us"],
                 r["ratio"], r["ratio_steady"], len(runs),
                 " ".join("%.2f" % x["ratio"] for x in runs)))
        self.res["lockstep"] = rows
        # cross-check: sim/bench's own tool (smoke scenarios, start-up excluded by difference)
        try:
            lf = os.path.join(self.out, "bench_sim.log")
            self.run([self.exe("bench_sim")], lf, check=False)
            text = open(lf).read()
            i = text.find("== lock-step")
            self.res["bench_sim"] = text[i:].strip() if i >= 0 else text.strip()
            log("  bench_sim (cross-check):\n    " + self.res["bench_sim"].replace("\n", "\n    "))
        except RuntimeError as e:
            log("  bench_sim skipped: %s" % e)

    def lockstep_once(self, name, src, robot, period, k):
        rep, flog = self.scenario(src, "full_%s_%d" % (name, k))
        m = rep["metrics"]
        sim_t, wall = m["sim_time_s"], m["wall_time_s"]
        ticks = round(sim_t / period) + 1
        st, act = tick_times(flog, [robot])
        full_steady = steady_tick_us(st[robot])
        lat = latencies_us(st[robot], act[robot])
        # the bare run: same world, same sim time
        by = self.bare_yaml(src, sim_t, os.path.join(self.out, "bare_%s.yaml" % name))
        bwall, blog = self.bare(by, [robot], "bare_%s_%d" % (name, k))
        bst, bact = tick_times(blog, [robot])
        bare_steady = steady_tick_us(bst[robot])
        hops = HOPS[name]
        # the same bare run with as many idle LCM processes as the stack has (its modules,
        # ms-launch, ms-scenario)
        n_idle = hops["procs"] + 2
        iwall, ilog = self.bare(by, [robot], "bare_idle_%s_%d" % (name, k), idle=n_idle)
        ist, iact = tick_times(ilog, [robot])
        hop_cost = hops["small"] * self.hop_us("small") + hops["large"] * self.hop_us("large")
        r = {
            "scenario": name, "robot": robot, "period_ms": period * 1e3, "ticks": ticks,
            "sim_time_s": sim_t, "outcome": m.get("outcome"),
            "missed_deadlines": m.get("missed_deadlines"),
            "full_rtf": m["realtime_factor"], "full_wall_s": wall,
            "full_tick_us": wall * 1e6 / ticks, "full_steady_tick_us": full_steady,
            "full_lat_p50_us": pct(lat, 0.5), "full_lat_p99_us": pct(lat, 0.99),
            "bare_rtf": sim_t / bwall, "bare_wall_s": bwall, "bare_tick_us": bwall * 1e6 / ticks,
            "bare_steady_tick_us": bare_steady,
            "hops": hops, "hops_us": hop_cost,
            "full_sim_share_us": sim_share_us(st[robot], act[robot]),
            "bare_sim_share_us": sim_share_us(bst[robot], bact[robot]),
            "bare_lat_p50_us": pct(latencies_us(bst[robot], bact[robot]), 0.5),
            "n_idle": n_idle, "idle_tick_us": iwall * 1e6 / ticks,
            "idle_steady_tick_us": steady_tick_us(ist[robot]),
            "idle_sim_share_us": sim_share_us(ist[robot], iact[robot]),
        }
        r["ratio"] = r["full_tick_us"] / (r["bare_tick_us"] + hop_cost)
        r["ratio_steady"] = full_steady / (bare_steady + hop_cost)
        if not self.a.keep_logs:
            for f in (flog, blog, ilog):
                os.remove(f)
        return r

    # ---- 3. real-time latency -------------------------------------------------------------------
    def realtime(self):
        log("\n== 3. real-time (--realtime 1.0) omni_intercept: STATE -> ACTUATION per tick")
        src = os.path.join(SRC, "sim", "scenarios", "omni_intercept.yaml")
        rep, flog = self.scenario(src, "realtime_omni_intercept", realtime=1.0)
        st, act = tick_times(flog, ["omni1"])
        lat = latencies_us(st["omni1"], act["omni1"])
        hop = self.hop_us("small")
        r = {"ticks": len(st["omni1"]), "answered": len(lat), "p50_us": pct(lat, 0.5),
             "p99_us": pct(lat, 0.99), "max_us": max(lat) if lat else float("nan"),
             "hops": 4, "hops_us": 4 * hop, "outcome": rep["metrics"].get("outcome"),
             "sim_time_s": rep["metrics"].get("sim_time_s")}
        r["ratio_p50"] = r["p50_us"] / r["hops_us"]
        self.res["realtime"] = r
        log("  %d ticks, %d answered: latency p50 %.0f us, p99 %.0f us, max %.0f us; "
            "4 hops x one-hop p50 = %.0f us; p50 ratio %.2f" %
            (r["ticks"], r["answered"], r["p50_us"], r["p99_us"], r["max_us"], r["hops_us"],
             r["ratio_p50"]))

    # ---- 4. per-module compute --------------------------------------------------------------
    def modules(self):
        log("\n== 4. per-module compute (Google Benchmark executables, CPU time)")
        d = os.path.join(self.out, "gbench")
        os.makedirs(d, exist_ok=True)
        mt = "0.03" if self.a.quick else "0.1"
        rows = []
        for exe, extra in [("bench_omni_ball", []), ("bench_omni_nav", []),
                           ("ms-bench-diffdrive", ["--no-scenarios"]), ("bench_cart", []),
                           ("bench_render", [])]:
            try:
                path = self.exe(exe)
            except RuntimeError as e:
                log("  skipped: %s" % e)
                continue
            js = os.path.join(d, exe + ".json")
            rc, _ = self.run([path] + extra + ["--benchmark_min_time=" + mt,
                                               "--benchmark_repetitions=3",
                                               "--benchmark_out=" + js,
                                               "--benchmark_out_format=json"],
                             os.path.join(d, exe + ".log"), check=False)
            if rc != 0 or not os.path.exists(js):
                log("  %s failed (exit %d, see %s)" % (exe, rc, d))
                continue
            best = {}  # per benchmark the repetition with the least CPU time
            for b in json.load(open(js))["benchmarks"]:
                if b.get("run_type", "iteration") != "iteration":
                    continue
                unit = b.get("time_unit", "ns")
                scale = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}[unit]
                name = b.get("run_name", b["name"])
                row = {"exe": exe, "name": name, "label": b.get("label", ""),
                       "cpu_us": b["cpu_time"] * scale, "real_us": b["real_time"] * scale,
                       "iterations": b.get("iterations")}
                if name not in best:
                    rows.append(row)
                    best[name] = row
                elif row["cpu_us"] < best[name]["cpu_us"]:
                    best[name].update(row)
        for r in rows:
            log("  %-20s %-40s %12.2f us CPU  %12.2f us wall" %
                (r["exe"], r["name"], r["cpu_us"], r["real_us"]))
        self.res["modules"] = rows

    # ---- 5. scaling with robots -------------------------------------------------------------
    def scaling(self):
        log("\n== 5. lock-step real-time factor vs number of diffdrive robots")
        src = os.path.join(SRC, "sim", "scenarios", "diffdrive_free_left.yaml")
        duration = 5.0 if self.a.quick else 10.0
        rows = []
        for n in [1, 2, 4]:
            sc = yaml.safe_load(open(src))
            base = sc["robots"][0]
            robots = []
            for k in range(n):
                r = json.loads(json.dumps(base))  # deep copy
                dy = -1.5 * k  # translated copies 1.5 m apart: never within reach
                r["name"] = "dd%d" % (k + 1)
                r["pose"] = [base["pose"][0], base["pose"][1] + dy, base["pose"][2]]
                g = base["task"]["goal"]
                r["task"]["goal"] = [g[0], g[1] + dy, g[2]]
                robots.append(r)
            sc["robots"] = robots
            sc["name"] = "bench_diffdrive_x%d" % n
            sc["field"]["y_min"] = min(sc["field"]["y_min"], base["pose"][1] - 1.5 * n - 1.0,
                                       base["task"]["goal"][1] - 1.5 * n - 1.0)
            sc["duration_s"] = duration
            sc["end"] = {"type": "duration"}
            sc.pop("expect", None)
            path = os.path.join(self.out, "bench_diffdrive_x%d.yaml" % n)
            yaml.safe_dump(sc, open(path, "w"), sort_keys=False)
            names = [r["name"] for r in robots]
            runs = []
            for k in range(self.a.repeat):
                rep, flog = self.scenario(path, "scale_full_x%d_%d" % (n, k))
                st, _ = tick_times(flog, names)
                m = rep["metrics"]
                bwall, blog = self.bare(path, names, "scale_bare_x%d_%d" % (n, k))
                bst, _ = tick_times(blog, names)
                runs.append({"robots": n, "sim_time_s": m["sim_time_s"],
                             "full_rtf": m["realtime_factor"], "full_wall_s": m["wall_time_s"],
                             "full_steady_tick_us": steady_tick_us(st["dd1"]),
                             "bare_rtf": m["sim_time_s"] / bwall,
                             "bare_steady_tick_us": steady_tick_us(bst["dd1"]),
                             "missed_deadlines": m.get("missed_deadlines")})
                if not self.a.keep_logs:
                    os.remove(flog)
                    os.remove(blog)
            row = median_row(runs)
            rows.append(row)
            log("  %d robot(s): full x%.1f RT (steady %.0f us/tick)  bare x%.1f RT (steady %.0f "
                "us/tick)" % (n, row["full_rtf"], row["full_steady_tick_us"], row["bare_rtf"],
                              row["bare_steady_tick_us"]))
        self.res["scaling"] = rows

    # ---- 6. many omni robots (issue 15.3) ----------------------------------------------------
    def team(self):
        log("\n== 6. per-robot-tick cost vs number of omni robots (omni_team_10's robots)")
        src = os.path.join(SRC, "sim", "scenarios", "omni_team_10.yaml")
        duration = 4.0 if self.a.quick else 8.0
        full = yaml.safe_load(open(src))
        # Interleaved left/right so that every subset has robots crossing each other.
        left, right = full["robots"][:5], full["robots"][5:]
        order = [r for pair in zip(left, right) for r in pair]
        rows = []
        for n in [1, 4, 10]:
            sc = json.loads(json.dumps(full))
            sc["robots"] = json.loads(json.dumps(order[:n]))
            for r in sc["robots"]:  # absolute: an older build's tree may not have the file
                r["stack"] = os.path.join(SRC, r["stack"])
            sc["name"] = "bench_omni_team_x%d" % n
            sc["duration_s"] = duration
            sc["end"] = {"type": "duration"}
            sc.pop("expect", None)
            path = os.path.join(self.out, "bench_omni_team_x%d.yaml" % n)
            yaml.safe_dump(sc, open(path, "w"), sort_keys=False)
            names = [r["name"] for r in sc["robots"]]
            runs = []
            for k in range(self.a.repeat):
                rep, flog = self.scenario(path, "team_full_x%d_%d" % (n, k))
                st, _ = tick_times(flog, names)
                m = rep["metrics"]
                bwall, blog = self.bare(path, names, "team_bare_x%d_%d" % (n, k))
                bst, _ = tick_times(blog, names)
                f = steady_tick_us(st[names[0]])
                b = steady_tick_us(bst[names[0]])
                runs.append({"robots": n, "sim_time_s": m["sim_time_s"],
                             "full_rtf": m["realtime_factor"], "full_steady_tick_us": f,
                             "bare_steady_tick_us": b, "full_per_robot_us": f / n,
                             "bare_per_robot_us": b / n,
                             "collisions": m.get("collisions"),
                             "missed_deadlines": m.get("missed_deadlines")})
                if not self.a.keep_logs:
                    os.remove(flog)
                    os.remove(blog)
            row = median_row(runs)
            rows.append(row)
            log("  %2d robot(s): full %.0f us/tick (x%.1f RT), %.0f us per robot-tick; bare %.0f "
                "us/tick; missed %s" % (n, row["full_steady_tick_us"], row["full_rtf"],
                                        row["full_per_robot_us"], row["bare_steady_tick_us"],
                                        row["missed_deadlines"]))
        self.res["team"] = rows


def median_row(runs):
    """Field-wise median of the repeated runs (numbers only; the rest from the first)."""
    out = dict(runs[0])
    for k, v in runs[0].items():
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            vals = sorted(x[k] for x in runs if x[k] is not None and not
                          (isinstance(x[k], float) and math.isnan(x[k])))
            if vals:
                out[k] = vals[len(vals) // 2]
    # best of N (least disturbed by the other load on the machine): smallest tick costs
    for k in list(runs[0].keys()):
        if k.endswith("_us") and isinstance(runs[0][k], (int, float)):
            vals = [x[k] for x in runs if not (isinstance(x[k], float) and math.isnan(x[k]))]
            out["best_" + k] = min(vals) if vals else float("nan")
    out["runs"] = runs
    return out


def fmt(x, f="%.0f"):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "n/a"
    return f % x


def markdown(res):
    L = []
    la, lb = res["load_start"], res.get("load_end", (0, 0, 0))
    L.append("Measured %s; load average at start %.2f %.2f %.2f, at end %.2f %.2f %.2f "
             "(`uptime`: %s)." % (res["date_utc"], la[0], la[1], la[2], lb[0], lb[1], lb[2],
                                   res.get("uptime", "").strip()))
    L.append("")
    if "ping" in res:
        p = res["ping"]
        L.append("**1. Transport anchor** (`ms-lcm-ping`, one hop = publish → pong's receive)")
        L.append("")
        L.append("| size | hop p50 µs | hop p99 µs | rtt p50 µs | loss % |")
        L.append("|---|---|---|---|---|")
        for s, v in sorted(p["sizes"].items(), key=lambda kv: int(kv[0])):
            L.append("| %s B | %s | %s | %s | %.2f |" % (s, fmt(v["hop_p50_us"], "%.1f"),
                                                       fmt(v["hop_p99_us"], "%.1f"),
                                                       fmt(v["rtt_p50_us"], "%.1f"), v["loss_pct"]))
        L.append("")
        L.append("Max lossless rate, 100 B: %s Hz (probe doubles from 1 kHz up to 64 kHz)." %
                 p["max_lossless_hz"])
        L.append("")
    if "lockstep" in res:
        L.append("**2. Lock-step: bare sim (trivial responder) vs full stack** (best of %d runs "
                 "each: smallest tick cost; the median ratio in the last column)" %
                 len(res["lockstep"][0]["runs"]))
        L.append("")
        L.append("| scenario | ticks | bare µs/tick (RT×) | full µs/tick (RT×) | hops (µs) | "
                 "**full / (bare + hops)** | steady bare / full µs/tick | steady ratio | "
                 "lock-step STATE→ACTUATION p50 / p99 µs | median ratio (per run) |")
        L.append("|---|---|---|---|---|---|---|---|---|---|")
        for r in res["lockstep"]:
            h = r["hops"]
            per = (r["period_ms"] * 1e3)
            L.append("| %s | %d | %s (%s) | %s (%s) | %d%s (%s) | **%s** | %s / %s | %s | %s / %s "
                     "| %s (%s) |" % (
                r["scenario"], r["ticks"], fmt(r["best_bare_tick_us"]),
                fmt(per / r["best_bare_tick_us"], "%.1f"), fmt(r["best_full_tick_us"]),
                fmt(per / r["best_full_tick_us"], "%.1f"), h["small"] + h["large"],
                " incl. 1 MB" if h["large"] else "", fmt(r["hops_us"]),
                fmt(r["best_ratio"], "%.2f"), fmt(r["best_bare_steady_tick_us"]),
                fmt(r["best_full_steady_tick_us"]), fmt(r["best_ratio_steady"], "%.2f"),
                fmt(r["full_lat_p50_us"]), fmt(r["full_lat_p99_us"]), fmt(r["ratio"], "%.2f"),
                " ".join("%.2f" % x["ratio"] for x in r["runs"])))
        L.append("")
        if "bench_sim" in res:
            L.append("Cross-check, `build/bin/bench_sim` (sim/bench: smoke scenarios, 30 s minus "
                     "1 s runs so start-up is excluded; its own output):")
            L.append("")
            L.append("```")
            L.append(res["bench_sim"])
            L.append("```")
            L.append("")
        L.append("Where a lock-step tick goes (from the logs, median over ticks, median run): "
                 "sim share = STATE(t+1) − ACTUATION(t), the sim's physics + sensors + publish; "
                 "answer = STATE(t) → ACTUATION(t), the responder's or the stack's part.")
        L.append("")
        L.append("| scenario | bare: sim share / answer µs | bare + N idle LCM processes: "
                 "sim share µs, steady µs/tick (best) | full: sim share / answer µs | "
                 "full answer / (hops × one-hop p50) |")
        L.append("|---|---|---|---|---|")
        for r in res["lockstep"]:
            L.append("| %s | %s / %s | N=%d: %s, %s | %s / %s | %s |" % (
                r["scenario"], fmt(r["bare_sim_share_us"]), fmt(r["bare_lat_p50_us"]),
                r["n_idle"], fmt(r["idle_sim_share_us"]), fmt(r["best_idle_steady_tick_us"]),
                fmt(r["full_sim_share_us"]), fmt(r["full_lat_p50_us"]),
                fmt(r["full_lat_p50_us"] / r["hops_us"], "%.1f")))
        L.append("")
    if "realtime" in res:
        r = res["realtime"]
        L.append("**3. Real-time mode** (omni_intercept `--realtime 1.0`, outcome %s): "
                 "STATE(t) → ACTUATION(ref_utime t) at the logger, %d ticks (%d answered): "
                 "p50 **%s µs**, p99 %s µs, max %s µs; 4 hops × one-hop p50 = %s µs; "
                 "p50 / (4 hops) = **%s**." % (
                     r["outcome"], r["ticks"], r["answered"], fmt(r["p50_us"]), fmt(r["p99_us"]),
                     fmt(r["max_us"]), fmt(r["hops_us"]), fmt(r["ratio_p50"], "%.2f")))
        L.append("")
    if "modules" in res:
        L.append("**4. Per-module compute** (Google Benchmark, 3 repetitions, the one with the "
                 "least CPU time; CPU and wall time per call)")
        L.append("")
        L.append("| executable | benchmark | label | CPU µs | wall µs |")
        L.append("|---|---|---|---|---|")
        for r in res["modules"]:
            L.append("| %s | `%s` | %s | %s | %s |" % (r["exe"], r["name"], r.get("label", ""),
                                                      fmt(r["cpu_us"], "%.2f"),
                                                      fmt(r["real_us"], "%.2f")))
        L.append("")
        by = {r["name"]: r for r in res["modules"]}
        L.append("Vision and render ms per frame vs resolution (CPU time):")
        L.append("")
        L.append("| resolution | vision (bench_cart) ms | render colour + depth (bench_render) ms |")
        L.append("|---|---|---|")
        for w, h in [(320, 240), (640, 480), (1280, 960)]:
            v = by.get("BM_Vision/%d" % w)
            g = by.get("BM_Render/%d/%d/0" % (w, h))
            L.append("| %dx%d | %s | %s |" % (w, h, fmt(v["cpu_us"] / 1e3 if v else None, "%.2f"),
                                            fmt(g["cpu_us"] / 1e3 if g else None, "%.2f")))
        L.append("")
    if "scaling" in res:
        L.append("**5. Scaling with diffdrive robots** (each its own stack; lock-step, 10 s "
                 "sim; best of %d runs: smallest steady tick cost)" % len(res["scaling"][0]["runs"]))
        L.append("")
        L.append("| robots | full µs/tick (RT×) | bare µs/tick (RT×) | full / bare | full per robot "
                 "µs/tick | missed deadlines (median run) |")
        L.append("|---|---|---|---|---|---|")
        for r in res["scaling"]:
            f, b = r["best_full_steady_tick_us"], r["best_bare_steady_tick_us"]
            L.append("| %d | %s (%s) | %s (%s) | %s | %s | %s |" % (
                r["robots"], fmt(f), fmt(2e4 / f, "%.1f"), fmt(b), fmt(2e4 / b, "%.1f"),
                fmt(f / b, "%.2f"), fmt(f / r["robots"]), r["missed_deadlines"]))
        L.append("")
    if "team" in res:
        one = res["team"][0]["best_full_per_robot_us"]
        L.append("**6. Many omni robots** (omni_team_10's robots, each its own nav stack, "
                 "crossing; lock-step; best of %d runs: smallest steady tick cost)" %
                 len(res["team"][0]["runs"]))
        L.append("")
        L.append("| robots | full µs/tick (RT×) | full per robot-tick µs | / 1-robot figure | "
                 "bare µs/tick | missed deadlines | collisions |")
        L.append("|---|---|---|---|---|---|---|")
        for r in res["team"]:
            f = r["best_full_steady_tick_us"]
            L.append("| %d | %s (%s) | %s | %s | %s | %s | %s |" % (
                r["robots"], fmt(f), fmt(2e4 / f, "%.1f"), fmt(r["best_full_per_robot_us"]),
                fmt(r["best_full_per_robot_us"] / one, "%.2f"), fmt(r["best_bare_steady_tick_us"]),
                r["missed_deadlines"], r["collisions"]))
        L.append("")
    return "\n".join(L)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=os.path.join(SRC, "build"))
    ap.add_argument("--out", default=None, help="work dir (default: a temp dir, removed)")
    ap.add_argument("--keep", action="store_true", help="keep the work dir")
    ap.add_argument("--quick", action="store_true", help="shorter runs, one repetition")
    ap.add_argument("--repeat", type=int, default=5, help="repetitions of the lock-step runs "
                    "(sections 2 and 5; the median is reported)")
    ap.add_argument("--keep-logs", action="store_true", help="keep the LCM logs in the work dir")
    ap.add_argument("--only", default="1,2,3,4,5,6", help="sections to run, e.g. 1,2")
    ap.add_argument("--markdown", default=None, help="also write the tables to this file")
    ap.add_argument("--before", default=None, metavar="BUILD",
                    help="also measure this other build (e.g. main's), section by section "
                    "interleaved with --build, and print its tables first")
    ap.add_argument("--update-readme", action="store_true",
                    help="replace the results block of tools/bench/README.md with this run's")
    a = ap.parse_args()
    if a.quick:
        a.repeat = 1
    tmp = a.out is None
    if tmp:
        a.out = tempfile.mkdtemp(prefix="ms-bench-")
    os.makedirs(a.out, exist_ok=True)
    b = Bench(a)
    benches = [b]
    if a.before:
        import copy
        a0 = copy.copy(a)
        a0.build = a.before
        a0.out = os.path.join(a.out, "before")
        os.makedirs(a0.out, exist_ok=True)
        benches = [Bench(a0), b]
    log("motionstack benchmark %s, work dir %s, load %s" %
        (b.res["date_utc"], a.out, " ".join("%.2f" % x for x in b.res["load_start"])))
    only = set(a.only.split(","))
    rc = 0
    try:
        for sec, fn in (("123", "transport"), ("2", "lockstep"), ("3", "realtime"),
                        ("4", "modules"), ("5", "scaling"), ("6", "team")):
            if not only & set(sec):
                continue
            for x in benches:
                if len(benches) > 1:
                    log("-- build %s" % x.a.build)
                getattr(x, fn)()
    except (RuntimeError, subprocess.TimeoutExpired) as e:
        log("bench: error: %s" % e)
        rc = 1
    except KeyboardInterrupt:
        rc = 130
    finally:
        for x in benches:
            x.procs.stop_all()
    for x in benches:
        x.res["load_end"] = os.getloadavg()
        x.res["uptime"] = subprocess.run(["uptime"], capture_output=True, text=True).stdout
    md = markdown(b.res)
    if a.before:
        md = ("### Before: build %s\n\n%s\n\n### After: build %s\n\n%s" %
              (a.before, markdown(benches[0].res), a.build, md))
        json.dump(benches[0].res, open(os.path.join(a.out, "results_before.json"), "w"),
                  indent=1)
    log("\n" + md)
    json.dump(b.res, open(os.path.join(a.out, "results.json"), "w"), indent=1)
    if a.markdown:
        open(a.markdown, "w").write(md + "\n")
    if a.update_readme and rc == 0:
        p = os.path.join(HERE, "README.md")
        text = open(p).read()
        begin, end = "<!-- results:begin -->", "<!-- results:end -->"
        i, j = text.find(begin), text.find(end)
        if i >= 0 and j > i:
            open(p, "w").write(text[:i + len(begin)] + "\n" + md + "\n" + text[j:])
            log("results written to %s" % p)
    if tmp and not a.keep:
        shutil.rmtree(a.out, ignore_errors=True)
    else:
        log("work dir kept: %s" % a.out)
    return rc


if __name__ == "__main__":
    sys.exit(main())
