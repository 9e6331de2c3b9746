"""What `dt-drake soak` measured (dt_drake.apps.soak): the report's checks of the issue's point 2, the
one-screen summary and the torque figure, from the injector's record (`Link`), the two
processes' summaries (bridge.json, robot.json) and the robot side's per-step record
(robot.npz, `dt_drake.systems.command_monitor`)."""

from __future__ import annotations

import dataclasses as dc
import json
import math
from pathlib import Path

import numpy as np

from dt_drake.core import a1, atomic_file
from dt_drake.lcm.unitree import CHANNEL_LOW_CMD as LOW_CMD, CHANNEL_LOW_STATE as LOW_STATE
from dt_drake.core.soak_config import EVENT_FAULTS, FAULTS, RATE_FAULTS, STALL


def _read_json(path: Path) -> dict | None:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def _distribution(values) -> dict:
    v = np.asarray(values, float)
    if not v.size:
        return {"n": 0}
    return {"n": int(v.size), "min": float(v.min()), "median": float(np.median(v)),
            "p95": float(np.percentile(v, 95)), "max": float(v.max()),
            "values": [round(float(x), 6) for x in v]}


def damping_episodes(t: np.ndarray, damping: np.ndarray) -> list[tuple[int, int]]:
    """(first damping index, first servo index after it) of every damping run after the first
    servo command (the start's waiting damping is not one)."""
    servo = np.flatnonzero(damping < 0.5)
    if not servo.size:
        return []
    d = (damping[servo[0]:] > 0.5).astype(np.int8)
    edges = np.diff(d)
    starts = np.flatnonzero(edges == 1) + 1 + servo[0]
    ends = np.flatnonzero(edges == -1) + 1 + servo[0]
    return [(int(s), int(ends[ends > s][0]) if (ends > s).any() else len(t)) for s in starts]


def analyse(config, scenario, link, segments, resets, bridge, robot, codes, out) -> dict:
    from dt_drake.systems.safety_layer import MODE_DAMPING

    hw = scenario.hardware
    rb, rr = _read_json(out / "bridge.json"), _read_json(out / "robot.json")
    rec = dict(np.load(out / "robot.npz")) if (out / "robot.npz").exists() else None
    t = rec["t"].astype(float) if rec is not None else np.zeros(0)
    checks, faults = {}, {}
    for s in segments:
        f = faults.setdefault(s.fault, {"segments": 0, "simulated_s": 0.0})
        f["segments"] += 1
        f["simulated_s"] += s.duration
    for name, direction in (("state", link.states), ("command", link.commands)):
        for kind, n in direction.counts.items():
            fault = kind.split()[0]
            if fault in RATE_FAULTS:
                faults.setdefault(fault, {"segments": 0, "simulated_s": 0.0}).setdefault(
                    "injected", {}).setdefault(name, {})[kind] = n

    # Damping after a stopped or frozen state stream (the bridge's watchdog), after a stopped or
    # paused command stream (the robot's own timeout), and the first command after each.
    episodes = damping_episodes(t, rec["damping"]) if rec is not None else []

    # The host stalling a process: a stream the injector saw silent, the injector delivering
    # late, or the bridge falling behind its pace (its own record, in robot time).
    stalls, lags = list(link.stalls), (rb or {}).get("pace_lags") or []
    at = link.robot_time_at([bt for bt, _ in lags]) if lags else None
    if at is not None:
        stalls += [(float(rt), lag, "bridge's pace") for rt, (_, lag) in zip(at, lags)]

    def stalled(t0: float, t1: float) -> bool:
        """Whether the host stalled a process (or the injector) between robot times t0, t1."""
        return any(t0 - 0.05 <= rt <= t1 + 0.05 for rt, _, _ in stalls)

    latency = {"watchdog": [], "robot_timeout": []}
    stalled_latency = []
    missed = []
    for s in segments:
        if s.fault not in EVENT_FAULTS:
            continue
        ref = s.last_state if s.fault in ("state_stop", "frozen_state") else s.start
        hit = [i for i, _ in episodes if ref <= t[i] <= s.end + 0.5]
        key = "watchdog" if s.fault in ("state_stop", "frozen_state") else "robot_timeout"
        if not hit:
            missed.append(f"{s.fault} at {s.start:.3f} s")
        elif stalled(ref, t[hit[0]]):
            stalled_latency.append({"fault": s.fault, "at": ref, "latency": t[hit[0]] - ref})
        else:
            latency[key].append(t[hit[0]] - ref)
    bridge_damped = [rt for rt, mode, _ in link.status_log if mode == MODE_DAMPING]
    recoveries = []
    for i, j in episodes:
        if j >= len(t):
            continue
        by_bridge = any(t[i] - 0.1 <= rt <= t[j] for rt in bridge_damped)
        recoveries.append({"t": float(t[j]), "after_s": float(t[j] - t[i]),
                           "bridge_damped": by_bridge, "kp": float(rec["max_kp"][j]),
                           "q_error_rad": float(rec["max_q_error"][j])})
    soft = [r for r in recoveries if r["bridge_damped"]]
    soft_ok = [r["kp"] <= hw.soft_kp + 1e-3 and r["q_error_rad"] <= hw.jump_limit for r in soft]
    # The watchdog's budget, end to end: from the robot's last LowState that reached the bridge
    # to the robot applying damping (the bridge trips early enough for it: `watchdog_trip_age`).
    bound = hw.watchdog_timeout
    checks["damping_after_every_outage"] = not missed
    checks["damping_within_watchdog"] = bool(latency["watchdog"]) and \
        max(latency["watchdog"]) <= bound + 1e-9
    checks["soft_start_after_every_bridge_damping"] = bool(soft) and all(soft_ok)
    # Every damping of the bridge, in the segment it fell in; a watchdog damping anywhere but
    # in a stopped or frozen state stream is a false trip, unless the host stalled a process
    # (the robot's stream ends with its run: the bridge's watchdog then is not one either).
    dampings = []
    for rt, mode, reason in link.status_log:
        if mode != MODE_DAMPING or rt > config.duration - 0.1:
            continue
        inside = [x.fault for x in segments if x.start - 0.01 <= rt <= x.end + 0.05]
        dampings.append({"t": rt, "reason": reason.split(":")[0].split(" ")[0],
                         "segment": inside[0] if inside else "clean",
                         "host_stalled": stalled(rt - 0.1, rt)})
    false_trips = [d for d in dampings if d["reason"] == "watchdog" and
                   d["segment"] not in ("state_stop", "frozen_state") and not d["host_stalled"]]
    checks["watchdog_only_after_outages"] = not false_trips

    # The robot side's checks of every command, every tick.
    violations = (rr or {}).get("limit_violations")
    checks["no_limit_violation"] = violations is not None and not any(violations.values()) \
        and rr["commands_checked"] > 0

    # Refused payloads against the bad ones delivered.
    rejections = {}
    for name, direction, summary, received, refused in (
            ("state", link.states, rb, "state_payloads", "state_payloads_rejected"),
            ("command", link.commands, rr, "command_payloads", "command_payloads_rejected")):
        rejections[name] = {
            "bad_delivered": direction.counts["bad"],
            "rejected": sum((summary or {}).get(refused, {}).values()) if summary else None,
            "rejected_by_reason": (summary or {}).get(refused),
            "delivered": link.delivered[LOW_STATE if name == "state" else LOW_CMD],
            "received": (summary or {}).get(received)}
    # A datagram lost on loopback (a receiver that stalled past LCM's 30-message queue on this
    # loaded host) may have been a bad one: then the shortfall must not exceed the loss.
    for r in rejections.values():
        r["lost"] = r["delivered"] - (r["received"] or 0)
        short = r["bad_delivered"] - (r["rejected"] or 0)
        r["ok"] = bool(r["bad_delivered"]) and r["rejected"] is not None and \
            (short == 0 if r["lost"] == 0 else 0 <= short <= r["lost"])
    checks["rejected_equal_bad_delivered"] = all(r["ok"] for r in rejections.values())

    # No crash, no leak.
    checks["no_crash"] = codes == {"bridge": 0, "robot": 0} and rb is not None and rr is not None
    rss = {}
    first = segments[0].start if segments else math.inf
    for p in (bridge, robot):
        samples = [(rt, kb) for rt, kb in (p.rss if p else []) if rt >= first]
        if len(samples) >= 2:
            (_, a), (_, b) = samples[0], samples[-1]
            rss[p.name] = {"after_warm_up_mb": a / 1024, "end_mb": b / 1024,
                           "max_mb": max(kb for _, kb in samples) / 1024,
                           "growth": (b - a) / a, "samples": len(samples)}
    checks["rss_growth_below_5_percent"] = len(rss) == 2 and all(
        r["growth"] < 0.05 for r in rss.values())

    # The mild link: trotting on, not falling, not damping (unless the host stalled a process:
    # then the segment is counted apart, with the stall).
    mild = []
    for s in (s for s in segments if s.fault == "mild"):
        w = np.flatnonzero((t >= s.start) & (t < s.end))
        if not w.size:
            continue
        a, b = w[0], w[-1]
        damped = [t[i] for i, _ in episodes if s.start <= t[i] < s.end]
        mild.append({"start": s.start, "speed_mps": float(np.hypot(
            rec["base_x"][b] - rec["base_x"][a], rec["base_y"][b] - rec["base_y"][a]) /
            (t[b] - t[a])), "min_base_height_m": float(rec["base_z"][w].min()),
            "damping_ticks": int((rec["damping"][w] > 0.5).sum()),
            "host_stalled": bool(damped) and all(stalled(d - 0.1, d) for d in damped)})
    clean = [m for m in mild if not m["damping_ticks"]]
    checks["mild_link_keeps_trotting"] = bool(clean) and all(
        m["min_base_height_m"] > a1.FALL_HEIGHT and m["speed_mps"] > 0.2 for m in clean) and \
        all(m["host_stalled"] for m in mild if m["damping_ticks"])

    host = {"robot_realtime_factor": rr["simulated_s"] / rr["wall_s"] if rr else None,
            "bridge_fell_behind_real_time": rb.get("fell_behind_real_time") if rb else None,
            "bridge_resets_by_reason": _count(reason for _, reason in resets)}
    return {
        "duration_s": config.duration, "realtime_rate": config.realtime_rate,
        "seed": config.seed, "scenario": config.scenario,
        "scenario_overrides": config.scenario_overrides,
        "checks": {k: bool(v) for k, v in checks.items()},
        "passed": all(checks.values()), "faults": faults,
        "limit_violations": violations, "commands_checked": (rr or {}).get("commands_checked"),
        "saturated_ticks": (rr or {}).get("saturated_ticks"),
        "max_demanded_torque_nm": (rr or {}).get("max_demanded_torque"),
        "damping_latency_s": {k: _distribution(v) for k, v in latency.items()},
        "damping_latency_bound_s": bound, "missed_outages": missed,
        "damping_latency_host_stalled": stalled_latency,
        "host_stalls": {"n": len(stalls), "longest_s": max(
            (g for _, g, _ in stalls), default=0.0), "by_what": _count(
            w for _, _, w in stalls), "bridge_pace_threshold_s": hw.pace_lag_threshold,
            "bridge_max_pace_lag_s": (rb or {}).get("max_pace_lag_s")},
        "bridge_dampings": {"by_reason_and_segment": _count(
            f"{d['reason']} in {d['segment']}" + (" (host stalled)" if d["host_stalled"] else "")
            for d in dampings), "false_watchdog_trips": false_trips},
        "recoveries": {"n": len(recoveries), "after_bridge_damping": len(soft),
                       "soft_start": int(sum(soft_ok)), "list": recoveries},
        "rejections": rejections, "rss": rss, "mild": mild, "exit_codes": codes, "host": host,
        "link": {"state": dict(link.states.counts), "command": dict(link.commands.counts),
                 "out_of_order": {"state": link.out_of_order[LOW_STATE],
                                  "command": link.out_of_order[LOW_CMD]},
                 "jitter_keeps_order": config.jitter_keeps_order,
                 "robot_states_published": (rr or {}).get("states_published"),
                 "bridge_commands_sent": (rb or {}).get("commands_sent")},
        "segments": [dc.asdict(s) | {"rates": None} for s in segments],
    }


def _count(items) -> dict:
    out: dict = {}
    for k in items:
        out[k] = out.get(k, 0) + 1
    return out


def summary_lines(report: dict) -> list[str]:
    """The one-screen summary of a soak report."""
    lines = [f"soak: {report['duration_s']:g} s simulated at {report['realtime_rate']:g} x real "
             f"time, seed {report['seed']}: {'PASSED' if report['passed'] else 'FAILED'}"]
    lines.append(f"  {'fault':14s} {'segments':>8s} {'injected (state / command)':>28s}")
    for name in FAULTS:
        f = report["faults"].get(name)
        if not f:
            continue
        inj = f.get("injected", {})
        cell = " / ".join(str(inj.get(d, {}).get(name, 0)) for d in ("state", "command")) \
            if name in RATE_FAULTS else "-"
        lines.append(f"  {name:14s} {f['segments']:8d} {cell:>28s}")
    lat = report["damping_latency_s"]
    for key, label in (("watchdog", "state stream stopped or frozen -> robot damped"),
                       ("robot_timeout", "command stream stopped -> robot damped")):
        d = lat[key]
        if d["n"]:
            lines.append(f"  {label}: {d['min'] * 1e3:.1f} / {d['median'] * 1e3:.1f} / "
                         f"{d['max'] * 1e3:.1f} ms (min / median / max of {d['n']})")
    b = report["bridge_dampings"]
    lines.append(f"  bridge dampings: {b['by_reason_and_segment']}; false watchdog trips: "
                 f"{len(b['false_watchdog_trips'])}")
    r = report["recoveries"]
    lines.append(f"  recoveries after the bridge damped: {r['soft_start']} of "
                 f"{r['after_bridge_damping']} by soft start")
    for name, j in report["rejections"].items():
        lines.append(f"  {name} payloads: {j['bad_delivered']} bad delivered, {j['rejected']} "
                     f"rejected {j['rejected_by_reason']}; {j['received']} of {j['delivered']} "
                     f"received ({j['lost']} lost on loopback)")
    v = report["limit_violations"]
    lines.append(f"  limit violations on the robot side: {v} over {report['commands_checked']} "
                 f"commands; motors' clamp at {report['saturated_ticks']} ticks (largest ask "
                 f"{report['max_demanded_torque_nm'] or 0:.1f} N m)")
    for name, r in report["rss"].items():
        lines.append(f"  {name} RSS {r['after_warm_up_mb']:.0f} -> {r['end_mb']:.0f} MB "
                     f"({100 * r['growth']:+.1f} %)")
    mild = report["mild"]
    clean = [m for m in mild if not m["damping_ticks"]]
    if clean:
        lines.append(f"  mild link: {len(clean)} of {len(mild)} segments trotted through "
                     f"({min(m['speed_mps'] for m in clean):.2f}-"
                     f"{max(m['speed_mps'] for m in clean):.2f} m/s, base >= "
                     f"{min(m['min_base_height_m'] for m in clean):.3f} m); "
                     f"{sum(m['host_stalled'] for m in mild)} damped after a host stall")
    ooo = report["link"].get("out_of_order", {"state": {}, "command": {}})
    lines.append("  delivered out of order (state / command): " + (", ".join(
        f"{f} {ooo['state'].get(f, 0)} / {ooo['command'].get(f, 0)}"
        for f in sorted({*ooo["state"], *ooo["command"]})) or "none"))
    h = report["host_stalls"]
    lines.append(f"  host stalls (a stream silent > {STALL * 1e3:g} ms simulated, or the bridge "
                 f"> {h['bridge_pace_threshold_s'] * 1e3:g} ms behind its pace): {h['n']} "
                 f"{h['by_what']}, longest {h['longest_s'] * 1e3:.0f} ms; outages timed across "
                 f"one: {len(report['damping_latency_host_stalled'])}")
    lines.append("  checks: " + ", ".join(f"{k} {'ok' if v else 'FAILED'}"
                                          for k, v in report["checks"].items()))
    return lines


def figure(record: Path, segments, path: Path) -> None:
    """Demanded and applied torque of the recorded joint around the first segment of each
    fault class."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if not record.exists() or not segments:
        return
    rec = np.load(record)
    t = rec["t"]
    first = {}
    for s in segments:
        first.setdefault(s.fault, s)
    cols = 4
    rows = math.ceil(len(first) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4 * cols, 2.6 * rows), squeeze=False)
    for ax, (name, s) in zip(axes.flat, first.items()):
        w = (t >= s.start - 0.1) & (t <= min(s.end, s.start + 0.6) + 0.4)
        ax.plot(t[w], rec["demand"][w], lw=0.8, label="commanded (at the true state)")
        ax.plot(t[w], rec["applied"][w], lw=0.8, label="applied")
        ax.axvspan(s.start, min(s.end, t[w][-1] if w.any() else s.end), color="0.85")
        ax.set_title(name, fontsize=9)
        ax.tick_params(labelsize=7)
    for ax in list(axes.flat)[len(first):]:
        ax.axis("off")
    axes[0][0].legend(fontsize=7)
    fig.supxlabel("robot time, s (shaded: the fault)")
    fig.supylabel(f"joint {int(rec['joint'])} torque, N m")
    fig.tight_layout()
    with atomic_file.replacing(path, "wb") as f:
        fig.savefig(f, format="png", dpi=110)
    plt.close(fig)
