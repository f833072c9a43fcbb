#!/usr/bin/env python3
"""Verdict of the firmware ground test in the emulated ARM computer
(tests/vm/firmware_ground_test.sh). Reads the guest console (markers and
event times), the candump log decoded by aarvis-canmon (--csv), the live
monitor's output and the host replay's frames.csv, and checks:

  fw_exit       aarvis-fw ran its --duration and exited 0
  rates         DROGUE_POS/QUALITY/CRITERIA/RAW and STATUS_A/B/C present at
                their rates outside the fault windows (see RATE_* below)
  e2e           no corrupt, repeated, wrong-data-id or wrong-length frame;
                frames lost only across the vcan0 outage
  lock          the tracker locked on (state tracking) and held it
  positions     DROGUE_RAW agrees with the host replay of the same frames
  can_fault     vcan0 down 2 s: nothing on the bus, the loop kept running
                (uptime continues), STATUS_B can_errors grew, traffic resumed
  camera_fault  feeder stopped 2 s: reported (camera-fault/stale health bit
                or the track coasting/lost) and the tracker locked again after
  commands      aarvis-canmon --live --command standby/track/reset: each
                accepted (STATUS_B), standby seen in STATUS_A and DROGUE_POS
  canmon_live   the live monitor on vcan0 decoded the firmware's frames,
                before and after the outage, with E2E clean
  rx_e2e        aarvis-rx-fc (the FC, on the receiver library alone): every
                aarvis message E2E clean (no wrong CRC/data ID/length/value,
                repeated or wrong-sequence frame), DROGUE_POS as many as
                candump recorded
  time_sync     aarvis's offset to the FC's clock (its summary) against the
                FC's true one (both on one kernel): the residual, |r| <= 1 ms
  sample_time   DROGUE_TIME on the FC's clock: synced on >= 90 % of the
                cycles, SampleTime increasing, the sample age at the FC >= -1 ms
                (a negative age is a wrong sync) with median <= 20 ms
  staleness     the FC's output is never valid without a DROGUE_POS on the
                bus within its timeout (from the candump log, not from the
                library), goes invalid (NO_NEW_DATA) in the vcan0 outage and
                fresh again after it
  recording     the guest's flight recording (the installed config's
                [recorder], full mode) held every cycle the firmware ran
                (none dropped or lost), and the host's aarvis-replay
                --recording reproduced every cycle's CAN frames bit for bit;
                its --can-log (the replayed frames the recorded bus took)
                equals the guest's candump log of aarvis's frames, frame for
                frame (ID and bytes, in order)
Each check prints "ground: PASS|FAIL <name>: <figures>"; exit 1 on any FAIL.
"""
import argparse
import bisect
import csv
import math
import re
import sys

# Rates. The loop runs at 60 Hz; under full-system emulation (TCG, no KVM,
# on a loaded 2-core build machine) the Cortex-A72 guest runs the vision
# pipeline far slower than a real A72, so cycles overrun and the executive
# skips periods: the per-cycle frames come at a lower rate, which is what
# is measured and stated; the floor only proves the loop is alive and
# publishing every cycle it runs. STATUS goes out every 12th cycle (5 Hz at
# 60 Hz): its rate must be >= 80 % of 1/12 of the per-cycle frames' rate.
RATE_POS_MIN_HZ = 2.0
STATUS_PER_CYCLE = 1.0 / 12.0  # 5 Hz at 60 Hz: every 12th cycle
# Positions. The VM run is not frame-synchronous (the feeder shows frame
# k = (t - t0) * 60; which frame each cycle captured is known only to the
# frame-interval uncertainty of the loopback and the emulated clock), so each
# VM DROGUE_RAW is compared with the replay's raw estimates of the frames on
# show within +-WINDOW_S of its exposure time, and the closest is taken.
# Tolerance: the ICD resolves 1 mm; the replay and the firmware run the same
# code on the same bytes, but the tracker starts each frame from its own
# previous ROI (the VM skips frames the replay sees) and converges to within
# its epsilon, i.e. sub-pixel: 1 px at the light scenario's 6..1 m range with
# fx = 1080 is 0.6..5.6 mm laterally and ~1 % of range in depth (the drogue's
# 0.61 m over ~100 px). Stated tolerance: median 3D difference <= 2 cm and
# 90 % of the samples within 5 cm.
WINDOW_S = 0.25
POS_MEDIAN_TOL_M = 0.02
POS_P90_TOL_M = 0.05


def read_console(path):
    ev, feed0, gap = {}, None, []
    lines = open(path, errors="replace").read().splitlines()
    for ln in lines:
        m = re.search(r"AARVIS-GROUND-EVENT: (\w+) real=([0-9.]+)", ln)
        if m:
            ev[m.group(1)] = float(m.group(2))
        m = re.search(r"AARVIS-FEED: start t0_real=([0-9.]+)", ln)
        if m:
            feed0 = float(m.group(1))
        m = re.search(r"AARVIS-FEED: gap (begin|end) t=[0-9.]+ real=([0-9.]+)", ln)
        if m:
            gap.append((m.group(1), float(m.group(2))))
    return lines, ev, feed0, gap


def read_bus(path):
    rows = []
    with open(path) as f:
        for r in csv.DictReader(f):
            r["t"] = float(r["time_s"])
            rows.append(r)
    return rows


def num(r, k):
    v = r.get(k, "")
    if v in ("", None):
        return None
    return float(int(v, 16)) if v.startswith("0x") else float(v)


class Verdict:
    def __init__(self):
        self.failed = []

    def check(self, name, ok, text):
        print(f"ground: {'PASS' if ok else 'FAIL'} {name}: {text}")
        if not ok:
            self.failed.append(name)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--console", required=True)
    ap.add_argument("--bus-csv", required=True)
    ap.add_argument("--canmon-summary", required=True)
    ap.add_argument("--live", required=True)
    ap.add_argument("--replay", required=True)
    ap.add_argument("--fw-rc", required=True)
    ap.add_argument("--fps", type=float, required=True)
    ap.add_argument("--slowdown", type=float, default=1.0)
    ap.add_argument("--fc-csv", required=True)
    ap.add_argument("--fc-summary", required=True)
    ap.add_argument("--fc-clock-offset-us", type=int, required=True)
    ap.add_argument("--fc-timeout-ms", type=float, required=True)
    ap.add_argument("--bus-log", required=True, help="the guest's candump -l log")
    ap.add_argument("--recording-summary", required=True, help="aarvis-replay --recording's output")
    ap.add_argument("--recording-rc", required=True)
    ap.add_argument("--recording-can-log", required=True, help="aarvis-replay --recording --can-log")
    a = ap.parse_args()
    v = Verdict()
    lines, ev, feed0, gap = read_console(a.console)
    bus = read_bus(a.bus_csv)
    by = {}
    for r in bus:
        by.setdefault(r["message"], []).append(r)

    # fw_exit
    rc = open(a.fw_rc).read().strip()
    summary = [ln for ln in lines if ln.startswith("cycles ") or "SocketCAN vcan0:" in ln or ln.startswith("camera:")]
    v.check("fw_exit", rc == "0" and any(ln.startswith("cycles ") for ln in lines),
            f"exit {rc}; " + " | ".join(s.strip() for s in summary[:3]))

    need = ["fw_start", "fw_end", "can_down", "can_up", "feed_stop", "feed_resume", "cmd_standby", "cmd_track",
            "cmd_reset"]
    missing = [k for k in need if k not in ev]
    if missing or feed0 is None or not bus:
        v.check("markers", False, f"missing events {missing}, feeder start {feed0}, {len(bus)} bus frames")
        return 1
    t_down, t_up = ev["can_down"], ev["can_up"]
    gaps = dict(gap)
    g0, g1 = gaps.get("begin"), gaps.get("end")
    if g0 is None or g1 is None:
        v.check("markers", False, f"no feeder gap markers ({gap})")
        return 1
    t_cmd = ev["cmd_standby"]
    pos = by.get("DROGUE_POS", [])
    t_first = pos[0]["t"] if pos else 0.0
    t_last = pos[-1]["t"] if pos else 0.0

    # rates, in the steady windows: before the first fault (after 1 s) and
    # between the camera fault's recovery and the first command
    wins = [(t_first + 1.0, t_down - 0.2), (g1 + 3.0, t_cmd - 0.2)]
    span = sum(max(0.0, b - a) for a, b in wins)
    def count(m):
        return sum(1 for r in by.get(m, []) if any(a <= r["t"] < b for a, b in wins))
    rates = {m: (count(m) / span if span > 0 else 0.0) for m in
             ["DROGUE_POS", "DROGUE_QUALITY", "DROGUE_CRITERIA", "DROGUE_RAW", "STATUS_A", "STATUS_B", "STATUS_C"]}
    # the four per-cycle frames go out together (a window edge may split one cycle's group)
    per_cycle = [count(m) for m in ["DROGUE_POS", "DROGUE_QUALITY", "DROGUE_CRITERIA", "DROGUE_RAW"]]
    per_cycle_equal = max(per_cycle) - min(per_cycle) <= len(wins)
    ok = (span > 4.0 and rates["DROGUE_POS"] >= RATE_POS_MIN_HZ and per_cycle_equal
          and min(rates[m] for m in ["STATUS_A", "STATUS_B", "STATUS_C"])
          >= 0.8 * STATUS_PER_CYCLE * rates["DROGUE_POS"])
    v.check("rates", ok, f"{span:.1f} s of steady windows: " + ", ".join(f"{m} {r:.1f} Hz" for m, r in rates.items())
            + f" (per-cycle frames equal: {per_cycle_equal}; floor {RATE_POS_MIN_HZ} Hz, STATUS >= 0.8/12 of it)")
    ratio = rates["STATUS_A"] / rates["DROGUE_POS"] if rates["DROGUE_POS"] > 0 else 0
    print(f"ground: figure: status/position ratio {ratio:.3f} (1/12 = 0.083 at 60 Hz / 5 Hz)")

    # e2e: canmon's per-frame verdict for CRC and data ID; losses from the
    # alive counter alone (+1 per frame sent). canmon's own "lost" column
    # also counts the periods an overrunning loop skipped (it assumes one
    # frame every 1/60 s), which the emulated run does all the time.
    bad = [r for r in bus if r["e2e"] not in ("ok", "lost")]
    gaps_out, gaps_in, n_missing = [], 0, 0
    for m, rows in by.items():
        if m == "COMMAND":
            continue
        for p, q in zip(rows, rows[1:]):
            d = (int(q["counter"]) - int(p["counter"])) % 16
            if d != 1:
                n_missing += (d - 1) % 16
                if p["t"] <= t_up + 0.5 and q["t"] >= t_down - 0.5:
                    gaps_in += 1
                else:
                    gaps_out.append((m, p["time_s"], q["time_s"], d))
    v.check("e2e", not bad and not gaps_out,
            f"{len(bus)} frames; CRC/data-ID/length errors {len(bad)}; alive-counter gaps {gaps_in} across the "
            f"vcan0 outage, {len(gaps_out)} elsewhere"
            + (f"; first bad: {bad[0]['time_s']} {bad[0]['message']} {bad[0]['e2e']}" if bad else "")
            + (f"; first gap: {gaps_out[0]}" if gaps_out else ""))
    lost_canmon = sum(int(r["lost"] or 0) for r in bus)
    print(f"ground: figure: canmon time-based 'lost' {lost_canmon} (skipped periods of the overrunning loop included)")

    # lock: locked within 5 s of the first frame and held. Steady windows:
    # 3 s after the first lock .. vcan0 down, camera recovery + 3 s ..
    # standby. Held: >= 90 % of the cycles have a valid output (tracking, or
    # coasting through a cycle the emulated camera delivered no fresh frame)
    # and at most one loss spell per window (the emulated camera can stall
    # past the 500 ms coast time now and then: the firmware then reports
    # lost, which is right), each window ending in tracking.
    first_lock = next((r["t"] for r in pos if r["state"] == "tracking"), None)
    wins_l = [((first_lock or t_first) + 3.0, t_down - 0.2), (g1 + 3.0, t_cmd - 0.2)]
    n_st = valid = tracking = 0
    spells, ends_tracking = [], []
    for a0, a1 in wins_l:
        st = [r["state"] for r in pos if a0 <= r["t"] < a1]
        n_st += len(st)
        valid += sum(1 for x in st if x in ("tracking", "coasting"))
        tracking += sum(1 for x in st if x == "tracking")
        spells.append(sum(1 for p, q in zip(["tracking"] + st, st)
                          if q in ("lost", "detecting") and p not in ("lost", "detecting")))
        ends_tracking.append(bool(st) and st[-1] in ("tracking", "coasting"))
    v.check("lock", first_lock is not None and first_lock - t_first < 5.0 and n_st >= 15
            and valid >= 0.9 * n_st and max(spells) <= 1 and all(ends_tracking),
            f"first tracking {((first_lock or 0) - t_first):.2f} s after the first frame; held in {n_st} steady cycles: "
            f"valid {100 * valid / max(n_st, 1):.0f} % (tracking {100 * tracking / max(n_st, 1):.0f} %, the rest coasting "
            f"over cycles without a fresh frame), loss spells per window {spells}, tracking at the window ends {ends_tracking}")

    # positions vs the host replay
    rep = []
    with open(a.replay) as f:
        for r in csv.DictReader(f):
            if r["raw_valid"] in ("1", "true"):
                rep.append((int(r["frame"]), float(r["probe_x_m"]), float(r["probe_y_m"]), float(r["probe_z_m"])))
    rep_frames = [k for k, *_ in rep]
    crit = by.get("DROGUE_CRITERIA", [])
    crit_t = [r["t"] for r in crit]
    diffs, axes = [], [[], [], []]
    for r in by.get("DROGUE_RAW", []):
        if r["valid"] not in ("1", "true") or r["source"] in ("none", ""):
            continue
        if g0 - 0.5 <= r["t"] <= g1 + 3.0:
            continue  # the camera-fault window: the frames on show are not the fed ones
        i = bisect.bisect_left(crit_t, r["t"] - 0.002)
        lat = num(crit[i], "latency_ms") if i < len(crit) and abs(crit[i]["t"] - r["t"]) < 0.01 else None
        t_exp = r["t"] - (lat or 0.0) * 1e-3
        world = a.fps / a.slowdown  # frames of the sequence per second on the feeder's clock
        k = (t_exp - feed0) * world
        lo = bisect.bisect_left(rep_frames, k - WINDOW_S * world)
        hi = bisect.bisect_right(rep_frames, k + WINDOW_S * world)
        if lo >= hi:
            continue
        p = (float(r["x_m"]), float(r["y_m"]), float(r["z_m"]))
        best = min(rep[lo:hi], key=lambda q: sum((p[j] - q[j + 1]) ** 2 for j in range(3)))
        d = [p[j] - best[j + 1] for j in range(3)]
        diffs.append(math.sqrt(sum(x * x for x in d)))
        for j in range(3):
            axes[j].append(abs(d[j]))
    if diffs:
        ds = sorted(diffs)
        med, p90 = ds[len(ds) // 2], ds[min(len(ds) - 1, int(0.9 * len(ds)))]
        ax = [sorted(x)[len(x) // 2] * 100 for x in axes]
        v.check("positions", med <= POS_MEDIAN_TOL_M and p90 <= POS_P90_TOL_M and len(diffs) >= 20,
                f"{len(diffs)} DROGUE_RAW vs replay (+-{WINDOW_S} s): median {100 * med:.2f} cm "
                f"(x {ax[0]:.2f} y {ax[1]:.2f} z {ax[2]:.2f} cm), p90 {100 * p90:.2f} cm, max {100 * ds[-1]:.2f} cm "
                f"(tolerance median {100 * POS_MEDIAN_TOL_M:.0f} cm, p90 {100 * POS_P90_TOL_M:.0f} cm)")
    else:
        v.check("positions", False, "no valid DROGUE_RAW to compare")

    # can_fault
    inside = [r for r in bus if t_down < r["t"] < t_up]
    after = [r for r in pos if r["t"] > t_up]
    resumed = after[0]["t"] - t_up if after else None
    sb = by.get("STATUS_B", [])
    before_err = [num(r, "can_errors") for r in sb if r["t"] < t_down]
    after_err = [num(r, "can_errors") for r in sb if r["t"] > t_up]
    sc = by.get("STATUS_C", [])
    up_before = [num(r, "uptime_s") for r in sc if r["t"] < t_down]
    up_after = [num(r, "uptime_s") for r in sc if r["t"] > t_up]
    loop_kept = bool(up_before and up_after and up_after[0] - up_before[-1] >= (t_up - t_down) - 1.5)
    grew = bool(before_err and after_err and after_err[0] > before_err[-1])
    v.check("can_fault", not inside and resumed is not None and resumed < 2.0 and grew and loop_kept,
            f"{len(inside)} frames while down ({t_up - t_down:.1f} s); DROGUE_POS back {resumed if resumed is None else round(resumed, 2)} s "
            f"after up; STATUS_B can_errors {before_err[-1] if before_err else '?'} -> {after_err[0] if after_err else '?'}; "
            f"uptime {up_before[-1] if up_before else '?'} -> {up_after[0] if up_after else '?'} s (loop kept running: {loop_kept})")

    # camera_fault: the feed stopped 2 s (vivid then shows its own pattern,
    # not the scene). Reported where the firmware can: no measurement
    # (DROGUE_RAW invalid, state coasting then lost) and/or the STATUS_A
    # camera-fault / stale-frame bits; the loop keeps publishing; the
    # drogue is found again after the feed resumes.
    sa = by.get("STATUS_A", [])
    win = [r for r in sa if g0 < r["t"] < g1 + 1.0]
    health_bits = [int(num(r, "health") or 0) for r in win]
    flagged = any(h & 0x3 for h in health_bits)
    states = sorted({r["state"] for r in pos if g0 + 0.5 < r["t"] < g1})
    raw_gap = [r for r in by.get("DROGUE_RAW", []) if g0 + 0.5 < r["t"] < g1]
    no_meas = sum(1 for r in raw_gap if r["valid"] in ("0", "false"))
    unmeasured = bool(raw_gap) and no_meas >= 0.5 * len(raw_gap)
    relock = next((r["t"] for r in pos if r["t"] > g1 and r["state"] == "tracking"), None)
    held_during = [r for r in pos if g0 < r["t"] < g1]
    v.check("camera_fault",
            (flagged or unmeasured) and relock is not None and relock - g1 < 5.0 and len(held_during) > 0,
            f"{len(held_during)} DROGUE_POS during the 2 s stop (loop kept running); no measurement in {no_meas} of "
            f"{len(raw_gap)} cycles, states {states}; STATUS_A health {sorted(set(health_bits))} (camera-fault/stale: "
            f"{flagged}); tracking again {(relock - g1) if relock else float('nan'):.2f} s after the feed resumed")

    # commands
    def first_after(rows, t, pred):
        return next((r["t"] - t for r in rows if r["t"] > t and pred(r)), None)
    # the COMMAND frames on the bus time the commands (canmon sends after
    # it has seen a STATUS_B); the console marks are the fallback
    cmd_frames = [r for r in bus if r["message"] == "COMMAND"]
    cmd_t = {r["command"]: r["t"] for r in cmd_frames}
    t_cmd = cmd_t.get("standby", t_cmd)
    t_tr, t_rs = cmd_t.get("track", ev["cmd_track"]), cmd_t.get("reset", ev["cmd_reset"])
    standby_a = first_after(sa, t_cmd, lambda r: r["tracking_enabled"] in ("0", "false"))
    standby_p = first_after(pos, t_cmd, lambda r: r["state"] == "standby")
    track_a = first_after(sa, t_tr, lambda r: r["tracking_enabled"] in ("1", "true"))
    acc = [int(num(r, "commands_accepted") or 0) for r in sb if r["t"] > t_rs + 0.3]
    acc0 = [int(num(r, "commands_accepted") or 0) for r in sb if r["t"] < t_cmd]
    rej = [int(num(r, "commands_rejected") or 0) for r in sb]
    cmds = [r for r in bus if r["message"] == "COMMAND"]
    # reset: the track is dropped and found again: the next cycle is a
    # detection (DROGUE_CRITERIA without tracker figures: MAE 0) or has no
    # measurement (the state may go straight back to tracking when the
    # detector finds the drogue at once)
    reset_det = first_after(by.get("DROGUE_CRITERIA", []), t_rs, lambda r: (num(r, "mae_coarse") or 0.0) == 0.0)
    reset_track = first_after(pos, t_rs + (reset_det or 0), lambda r: r["state"] == "tracking")
    conf = [ln for ln in lines if ln.startswith("firmware: accepted")]
    # STATUS comes every 12 cycles: allow two status periods at the achieved rate
    lim = max(3.0, 2.0 / max(rates["STATUS_A"], 0.1))
    ok = (standby_a is not None and standby_a < lim and standby_p is not None and standby_p < lim
          and track_a is not None and track_a < lim and acc and acc0 and acc[-1] - acc0[-1] == 3
          and rej and rej[-1] == 0 and len(cmds) == 3 and reset_det is not None and reset_track is not None
          and len(conf) == 3)
    fmt = lambda x: "never" if x is None else f"{x:.2f} s"
    v.check("commands", ok,
            f"{len(cmds)} COMMAND frames on the bus; standby in STATUS_A after {fmt(standby_a)}, in DROGUE_POS after "
            f"{fmt(standby_p)}; track in STATUS_A after {fmt(track_a)}; accepted "
            f"{acc0[-1] if acc0 else '?'} -> {acc[-1] if acc else '?'}, rejected {rej[-1] if rej else '?'} (limit {lim:.1f} s); reset: re-detected "
            f"after {fmt(reset_det)}, tracking again {fmt(reset_track)} later; canmon confirmed {len(conf)}/3")

    # canmon_live
    live = open(a.live, errors="replace").read().splitlines()
    lt = []
    for ln in live:
        m = re.match(r"([0-9]+\.[0-9]+) (0x[0-9A-Fa-f]+) (\w+)", ln)
        if m:
            lt.append((float(m.group(1)), m.group(3), ln))
    bad_live = [ln for ln in live if re.search(r"e2e=(corrupt|repeated|wrong)", ln)]
    summary_live = [ln for ln in live if "e2e errors total" in ln]
    n_pos_live = sum(1 for _, m, _ in lt if m == "DROGUE_POS")
    v.check("canmon_live", n_pos_live > 0.5 * len(pos) and not bad_live and bool(summary_live),
            f"{len(lt)} frames decoded live ({n_pos_live} DROGUE_POS of {len(pos)} recorded), "
            f"{len(bad_live)} E2E errors other than loss; {summary_live[0] if summary_live else 'no summary'}")

    check_flight_controller(v, a, lines, bus, by, t_down, t_up)
    check_recording(v, a, lines)

    print(f"ground: {'FAIL' if v.failed else 'PASS'} ({len(v.failed)} failed: {' '.join(v.failed) or 'none'})")
    return 1 if v.failed else 0


# The messages aarvis sends (the FC's own TIME_SYNC and the ground
# station's COMMAND are not aarvis's).
AARVIS_MESSAGES = ["DROGUE_POS", "DROGUE_QUALITY", "DROGUE_CRITERIA", "DROGUE_RAW", "STATUS_A", "STATUS_B",
                   "STATUS_C", "DROGUE_INTEGRITY", "DROGUE_VEL", "DROGUE_TIME", "NODE_STATUS"]
RESIDUAL_TOL_US = 1000      # docs/icd.md: "under a millisecond on an idle bus"
SAMPLE_AGE_MIN_US = -1000   # the age can be below 0 only by the residual
SAMPLE_AGE_MEDIAN_US = 20000


def check_flight_controller(v, a, lines, bus, by, t_down, t_up):
    """rx_e2e, time_sync, sample_time, staleness: the flight controller's view."""
    summary = open(a.fc_summary, errors="replace").read().splitlines()
    counts = {}
    for ln in summary:
        m = re.match(r"aarvis-rx-fc: message (\w+) (.*)", ln)
        if m:
            f = m.group(2).split()
            counts[m.group(1)] = {f[i]: int(f[i + 1]) for i in range(0, len(f) - 1, 2)}
    bad_kinds = ["wrong_crc", "wrong_data_id", "wrong_length", "bad_value", "repeated", "wrong_sequence"]
    bad = {m: {k: c[k] for k in bad_kinds if c.get(k, 0)} for m, c in counts.items() if m in AARVIS_MESSAGES}
    bad = {m: b for m, b in bad.items() if b}
    pos_bus = len(by.get("DROGUE_POS", []))
    pos_fc = counts.get("DROGUE_POS", {})
    missing = [m for m in AARVIS_MESSAGES if m not in counts]
    v.check("rx_e2e", not bad and not missing and pos_fc.get("frames", 0) >= 0.95 * pos_bus
            and pos_fc.get("accepted", 0) >= 0.95 * pos_fc.get("frames", 1),
            f"aarvis-rx-fc saw {pos_fc.get('frames', 0)} DROGUE_POS (candump {pos_bus}), accepted "
            f"{pos_fc.get('accepted', 0)}, initial {pos_fc.get('initial', 0)}, lost {pos_fc.get('lost', 0)}; "
            f"errors {bad or 'none'}; messages never seen {missing or 'none'}")

    # time_sync: the firmware's summary line against the FC's true offset
    ts = next((ln for ln in lines if ln.startswith("time sync:")), "")
    m = re.search(r"accepted (\d+), refused (\d+), offset updates (\d+); FC clock = local \+ (-?\d+) us "
                  r"\(updates ranged (-?\d+) \.\. (-?\d+) us\)", ts)
    fcs = next((ln for ln in summary if "TIME_SYNC sent" in ln), "")
    if m:
        acc, ref, upd, last, lo, hi = (int(x) for x in m.groups())
        o = a.fc_clock_offset_us
        r_last, r_lo, r_hi = last - o, lo - o, hi - o
        worst = max(abs(r_lo), abs(r_hi))
        v.check("time_sync", upd >= 10 and ref == 0 and worst <= RESIDUAL_TOL_US,
                f"{upd} offset updates from {acc} TIME_SYNC ({ref} refused; FC: {fcs.split(': ', 1)[-1]}); "
                f"residual (aarvis's offset - the FC's) last {r_last} us, over all updates {r_lo} .. {r_hi} us "
                f"(tolerance {RESIDUAL_TOL_US} us)")
    else:
        v.check("time_sync", False, f"no time sync line with an offset in the firmware's summary: '{ts}'")

    # sample_time and staleness from the FC's log
    rows = []
    with open(a.fc_csv) as f:
        for r in csv.DictReader(f):
            r["t"] = float(r["rt_s"])
            rows.append(r)
    cyc = [r for r in rows if r["kind"] == "cycle"]
    synced = [r for r in cyc if r["sync"] == "1" and r["time_valid"] == "1"]
    first_sync = synced[0]["t"] if synced else None
    after = [r for r in cyc if first_sync is not None and r["t"] >= first_sync]
    samples = [int(r["fc_us"]) - int(r["sample_age_us"]) for r in synced]
    backwards = sum(1 for p, q in zip(samples, samples[1:]) if q <= p)
    ages = sorted(int(r["sample_age_us"]) for r in synced)
    if ages:
        med = ages[len(ages) // 2]
        v.check("sample_time", len(synced) >= 0.9 * len(after) and len(synced) >= 20 and backwards == 0
                and ages[0] >= SAMPLE_AGE_MIN_US and med <= SAMPLE_AGE_MEDIAN_US,
                f"{len(synced)} of {len(after)} cycles since the first sync on the FC's clock "
                f"({len(cyc)} in all); SampleTime went backwards {backwards} times; sample age at the FC "
                f"min {ages[0]} p50 {med} p99 {ages[min(len(ages) - 1, len(ages) * 99 // 100)]} max {ages[-1]} us "
                f"(limits min >= {SAMPLE_AGE_MIN_US}, median <= {SAMPLE_AGE_MEDIAN_US} us)")
    else:
        v.check("sample_time", False, f"no synced cycle in {len(cyc)} (TIME_SYNC not received by aarvis?)")

    ticks = [r for r in rows if r["kind"] == "tick"]
    pos_t = [r["t"] for r in by.get("DROGUE_POS", [])]
    tmo = a.fc_timeout_ms * 1e-3
    unbacked = []
    for r in ticks:
        if r["valid"] != "1":
            continue
        i = bisect.bisect_right(pos_t, r["t"] + 0.002)  # candump and the FC stamp the same frame
        if i == 0 or r["t"] - pos_t[i - 1] > tmo + 0.005:
            unbacked.append(r["rt_s"])
    last_before = [t for t in pos_t if t < t_down]
    stale_from = (last_before[-1] if last_before else t_down) + tmo + 0.05
    outage = [r for r in ticks if stale_from < r["t"] < t_up]
    outage_bad = [r for r in outage if r["valid"] == "1" or r["e2e"] != "NO_NEW_DATA"]
    # fresh again: the library's age of the latest accepted DROGUE_POS is
    # within the timeout (valid also needs the fix's protection level within
    # the alert limit, which the emulated loop's 100-150 ms latency often
    # does not give at 4-5 m)
    back = next((r["t"] - t_up for r in ticks
                 if r["t"] > t_up and 0 <= int(r["age_us"]) <= a.fc_timeout_ms * 1000), None)
    v.check("staleness", not unbacked and outage and not outage_bad and back is not None and back < 3.0,
            f"{len(ticks)} FC ticks, {sum(1 for r in ticks if r['valid'] == '1')} valid, "
            f"{len(unbacked)} valid without a DROGUE_POS on the bus within {a.fc_timeout_ms:.0f} ms"
            + (f" (first at {unbacked[0]})" if unbacked else "")
            + f"; vcan0 outage: {len(outage)} ticks, {len(outage_bad)} not invalid/NO_NEW_DATA; fresh again "
            + (f"{back:.2f} s after the link came up" if back is not None else "never"))


def read_candump(path, ids):
    """(ID, data) of every frame in a candump -l log whose ID is in ids, in order."""
    out = []
    for ln in open(path, errors="replace"):
        m = re.match(r"\(\d+\.\d+\) \S+ ([0-9A-Fa-f]+)#([0-9A-Fa-f]*)\s*$", ln)
        if m and int(m.group(1), 16) in ids:
            out.append((int(m.group(1), 16), m.group(2).upper()))
    return out


def check_recording(v, a, lines):
    """recording: the guest's flight recording replayed on the host."""
    text = open(a.recording_summary, errors="replace").read()
    rc = open(a.recording_rc).read().strip()
    fw_cycles = next((int(m.group(1)) for ln in lines for m in [re.match(r"cycles (\d+) ", ln)] if m), None)
    rec = next((m for ln in lines for m in [re.match(
        r"recorder: run \d+, cycles (\d+), written (\d+), dropped (\d+) \(ring full\), lost (\d+)", ln)] if m),
        None)
    rep = re.search(r"reproduced (\d+) of (\d+) cycles: every CAN frame bit for bit", text)
    differs = re.search(r"first differs at (.*)", text)
    # aarvis's messages: base .. base + 11 except COMMAND (+7); TIME_SYNC (+12) is the FC's
    base = 0x300
    ids = {base + k for k in range(12) if k != 7}
    bus = read_candump(a.bus_log, ids)
    replayed = read_candump(a.recording_can_log, ids)
    first_diff = next((i for i, (x, y) in enumerate(zip(bus, replayed)) if x != y), None)
    same_log = bus == replayed and len(bus) > 0
    ok = (rc == "0" and rep is not None and rec is not None and fw_cycles is not None
          and int(rec.group(2)) == fw_cycles and rec.group(3) == "0" and rec.group(4) == "0"
          and int(rep.group(1)) == int(rep.group(2)) == fw_cycles and same_log)
    where = ""
    if not same_log:
        if first_diff is not None:
            where = (f"; first difference at aarvis frame {first_diff + 1}: bus {bus[first_diff][0]:03X}#"
                     f"{bus[first_diff][1]}, replayed {replayed[first_diff][0]:03X}#{replayed[first_diff][1]}")
        else:
            where = f"; the bus has {len(bus)} aarvis frames, the replay {len(replayed)}"
    v.check("recording", ok,
            f"firmware {fw_cycles} cycles; recorder "
            + (f"wrote {rec.group(2)}, dropped {rec.group(3)}, lost {rec.group(4)}" if rec else "no summary line")
            + f"; aarvis-replay --recording exit {rc}: "
            + (f"reproduced {rep.group(1)} of {rep.group(2)} cycles bit for bit" if rep
               else (f"differs at {differs.group(1)}" if differs else "no result line"))
            + f"; its CAN log {len(replayed)} aarvis frames vs the candump log's {len(bus)}"
            + (" (identical, in order)" if same_log else where))


if __name__ == "__main__":
    sys.exit(main())
