"""The paper's hardware gap course in simulation: gaps of 0.30, 0.21, 0.18 and 0.14 m with
0.14 m platforms (Results "Hardware Experimental Results", Fig. 7).

    dt-drake experiment hardware-course [--policy RUN] [--quick] [--out DIR]

`diagrams/gaps_hardware.yaml` with the policy in the Diagram
(`dt_drake.diagrams.simulate.run_simulation` with `policy` set: the CPG, pattern formation and PD
come from the policy's run, the terrain and the 10 s duration from the scenario), at 1 ms
physics, ground-truth state, the policy's own v_des.
Reported: gaps crossed, mean forward speed over the run and over the gap series, the peak speed,
each stride's gait with the transitions (where on the course), and the figures of
dt_drake.analysis.plots.plot_run (footfall.png first) plus course.png (base and feet in XZ).

The paper: the A1 crossed all four gaps at 1.3 m/s, trot -> pronk when reaching the gaps and
pronk -> trot after the last one.  There the gap distances came from the simulated course, not
from on-board vision; here the policy reads the simulated GapSensor.  The widest gap (0.30 m) is
wider than the U[0.14, 0.20] m the gap policy is trained on.
"""

from __future__ import annotations

import tempfile

import numpy as np

from dt_drake.experiments import common as c
from dt_drake.experiments import data
from dt_drake.experiments.experiment import ONE_POLICY, Experiment
from dt_drake.experiments.gap_crossing import segment_speeds

NAME = "hardware-course"
PAPER = {
    "widths_m": [0.30, 0.21, 0.18, 0.14],
    "platform_m": 0.14,
    "gaps_crossed": 4,
    "speed_mps": 1.3,
    "transitions": "trot -> pronk when reaching the gaps, pronk -> trot after the last gap",
}


def run(out_dir, policy=None, settings: c.Settings | None = None) -> dict:
    """results.json, results.md, hardware_course.npz and the run's figures in out_dir."""
    from dt_drake.analysis.report import signals_from_logs
    from dt_drake.core.config import replace_paths
    from dt_drake.core.scenario import load_scenario, with_time_step
    from dt_drake.diagrams.simulate import run_simulation, save_logs
    from dt_drake.training.evaluate import gait_report

    settings = settings or c.Settings()
    time_step = settings.physics_step()
    with tempfile.TemporaryDirectory(prefix="dt_drake_hardware_") as tmp:
        path, untrained = c.gap_policy(policy, settings, tmp, NAME)
        out = c.prepare_out(out_dir)
        changes = {"duration": c.QUICK_EPISODE_S} if settings.quick else {}
        scenario_file = data.require(c.HARDWARE_SCENARIO, NAME)
        scenario = replace_paths(load_scenario(scenario_file), {"policy": str(path), **changes})
        scenario = with_time_step(scenario, time_step)  # validated
        result = run_simulation(scenario)
    d, logs, r = result.diagram, result.logs, result.report
    gaps = [tuple(map(float, g)) for g in d.terrain.gaps]
    fall = (r["fall_time_s"], r["fall_cause"]) if r["fell"] else None
    save_logs(out / "hardware_course.npz", logs, gaps=gaps, fall=fall)
    mass = d.plant.CalcTotalMass(d.plant.CreateDefaultContext())
    signals = signals_from_logs(logs, mass)
    report = gait_report(signals if fall is None else signals.window(-np.inf, fall[0]), gaps)
    label = c.stand_in_label(settings.quick, untrained)
    plots = c.episode_plots(logs, out, gaps, "hardware course", label)
    widths = [b - a for a, b in gaps]
    entry = {
        "experiment": NAME, "paper": "Results 'Hardware Experimental Results', Fig. 7",
        "policy": c.policy_note(path, untrained), "quick": settings.quick,
        **c.stand_in_note(label),
        "scenario": c.HARDWARE_SCENARIO, "overrides": c.as_overrides(changes),
        "physics_step_s": time_step, "duration_s": r["duration_s"],
        "policy_gait": d.scenario.cpg.gait,
        "v_des": getattr(d.extra.get("policy"), "v_des", None),  # the PolicySystem's command
        "gaps": [list(g) for g in gaps], "widths_m": widths,
        "gaps_crossed": r.get("gaps_crossed"), "gaps_total": r.get("gaps_total"),
        "success_rate": r.get("success_rate"), "fell": r["fell"],
        "fall_time_s": r["fall_time_s"], "fall_cause": r["fall_cause"], "error": r.get("error"),
        "distance_m": r["distance_m"], "mean_forward_speed_mps": r["mean_forward_speed_mps"],
        **segment_speeds(logs, gaps),
        "cot": r.get("cot"), "peak_force_n": r.get("peak_force_n"),
        "gait_per_stride": [s["gait"] for s in report["strides"]],
        "strides": report["strides"], "transitions": report["transitions"],
        "run_up_gait": report["run_up_gait"], "gaps_gait": report["gaps_gait"],
        "paper_values": PAPER, "plots": plots, "log": "hardware_course.npz",
        "figures": plots["names"],
    }
    entry["statements"] = _statements(entry)
    c.write_json(out / "results.json", entry)
    (out / "results.md").write_text(_markdown(entry))
    return entry


def _statements(e: dict) -> list[dict]:
    tr = e["transitions"]
    into = [t for t in tr if t["to"] == "pronk"]
    back = [t for t in tr if t["from"] == "pronk" and t["to"] == "trot"]
    speed = e["gaps_mean_speed_mps"]
    return [
        {"statement": "all four gaps crossed", "holds": e["gaps_crossed"] == 4},
        {"statement": "over 1.3 m/s over the gaps", "holds": None if speed is None
         else speed >= 1.3},
        {"statement": "trot -> pronk when reaching the gaps",
         "holds": any(t["from"] == "trot" and t["segment"] in ("run_up", "gaps") for t in into)},
        {"statement": "pronk -> trot after the last gap",
         "holds": any(t["segment"] == "after" for t in back)},
    ]


def _markdown(e: dict) -> str:
    from dt_drake.training.evaluate import gait_text

    lines = ["# The hardware gap course in simulation", ""]
    lines += c.quick_note(e["policy"], c.Settings(quick=e["quick"]))
    lines += [f"`{e['scenario']}` with policy `{e['policy']['path']}` (its CPG: gait "
              f"`{e['policy_gait']}`, commanded v_des {c.fmt(e['v_des'])} m/s) at "
              f"{e['physics_step_s'] * 1e3:g} ms physics, "
              f"{e['duration_s']:.2f} s simulated"
              + (f"; stopped: {e['error']}" if e["error"] else "") + ".", ""]
    transitions = ", ".join(f"{t['from']} -> {t['to']} at {t['time']:.2f} s (x {t['base_x']:.2f} "
                            f"m, {t['segment']})" for t in e["transitions"]) or "none"
    p = e["paper_values"]
    lines += c.md_table(["", "ours (simulation)", "paper (A1 hardware)"], [
        ["gap widths (m)", ", ".join(f"{w:.2f}" for w in e["widths_m"]),
         ", ".join(f"{w:.2f}" for w in p["widths_m"])],
        ["gaps crossed", f"{e['gaps_crossed']} of {e['gaps_total']}"
         + (f" (fell at {e['fall_time_s']:.2f} s)" if e["fell"] else ""),
         f"{p['gaps_crossed']} of 4"],
        ["speed over the gaps (m/s)", c.fmt(e["gaps_mean_speed_mps"]), f"{p['speed_mps']}"],
        ["mean speed, whole run (m/s)", c.fmt(e["mean_forward_speed_mps"]), "–"],
        ["peak forward speed (m/s)", c.fmt(e["peak_speed_mps"]), "–"],
        ["gait run-up / over the gaps",
         f"{gait_text(e['run_up_gait'])} / {gait_text(e['gaps_gait'])}",
         "trot / pronk"],
        ["transitions", transitions, p["transitions"]],
    ])
    lines += ["", "The paper's statements on our run:", ""]
    lines += [f"- {s['statement']}: "
              f"{ {True: 'yes', False: 'no', None: 'cannot tell'}[s['holds']] }"
              for s in e["statements"]]
    lines += ["", "![footfalls](footfall.png)", "", "Other figures: "
              + ", ".join(f"[{n}]({n})" for n in e["figures"] if n != "footfall.png") + "."]
    lines += [f"- {name} not drawn: {why}" for name, why in e["plots"]["skipped"].items()]
    return "\n".join(lines) + "\n"



def summary(r: dict, request) -> list[str]:
    return [f"hardware course: gaps crossed {r['gaps_crossed']} / {r['gaps_total']}, "
            + (f"FELL at {r['fall_time_s']:.2f} s" if r["fell"] else "no fall")
            + f", speed over the gaps {c.fmt(r['gaps_mean_speed_mps'])} m/s (paper: 4 / 4 at "
            "1.3 m/s), transitions "
            + (", ".join(f"{t['from']}->{t['to']}" for t in r["transitions"]) or "none")]


EXPERIMENT = Experiment(
    NAME, "the 0.30 / 0.21 / 0.18 / 0.14 m hardware course in simulation",
    lambda q: run(q.out, q.policy, q.settings), summary,
    takes=frozenset({"policy", "time_step"}), once=ONE_POLICY,
    refuses={"episodes": "hardware-course is one run"})
