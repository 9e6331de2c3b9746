"""Paper Fig. 2A-B: CoT, CV of stride duration, lateral DCM offset, angular velocity and peak force
against speed for the flat-terrain walk and trot, second-order CoT fits and the energetically
optimal transition speed (EOTS) where they cross; `--extended`: Fig. 2C-style extended gaits.

    dt-drake experiment cot-speed [--policy RUN ...] [--episodes N] [--extended] [--quick]

Policies: models/policies/flat_walk and models/policies/flat_trot by default, or the `--policy`
folders given (each one's gait is its env's `scenario.cpg.gait`: walk or trot).  A gait without a
policy is reported as missing; its curve, and the EOTS, are then not drawn (never invented).

Each policy is judged by `dt-drake evaluate` at SPEEDS commanded speeds spread evenly over its
trained v_des range (walk [0.3, 1.0], trot [0.9, 2.1] m/s) with `--set episode.v_des=V`, which
fixes the commanded speed and keeps the trained omega bound f(v_des) (Methods "Normal Gait on Flat
Terrain"); EPISODES seeded episodes of DURATION_S each (the paper: 7 tests of 5 s) at 1 ms.  Per
speed: the mean (± std over the episodes that did not fall) of the achieved mean forward speed,
CoT, CV of stride duration, mean lateral DCM offset |y|, body angular velocity and peak contact
force, and the falls.  CoT is fitted by a second-order polynomial in the achieved speed over the
episodes that did not fall (as Granatosky et al. and the paper); the EOTS is where the walk fit
minus the trot fit changes sign from negative to positive inside the speeds both gaits reached
(together), else the result says they do not cross there.

`--extended` (Fig. 2C): the walk commanded at EXTENDED["walk"] (above its 1.0 m/s) and the trot
at EXTENDED["trot"] (below its 0.9 m/s), f(v_des) extrapolated along the trained schedule, and,
as the paper extends its gaits ("we manually altered the stride length mapping parameter",
Methods), the pattern formation's step length scaled by v_des / the range's edge (the walk's
1.0 m/s, the trot's 0.9 m/s): longer steps for the faster walk, shorter for the slower trot.  The
paper's policies were trained at one speed (walk 0.4-0.5, trot 0.85-0.95 m/s) and only the step
length changed; the shipped policies cover wide ranges, so they are also commanded outside them
and meet commands (v_des observations) they never saw.

`--quick`: one 2 s episode a speed at the policy's training step (flat_trot: 2.5 ms), every other
extended speed.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from dt_drake.core.config import ConfigError
from dt_drake.experiments import common as c
from dt_drake.experiments import data
from dt_drake.experiments.experiment import Experiment

NAME = "cot-speed"
SPEEDS = 8
EPISODES = 7
DURATION_S = 5.0
QUICK_EPISODES = 1
# --quick: episodes of 2 s, and every other extended speed.
QUICK_DURATION_S = 2.0
GAITS = ("walk", "trot")
COLORS = {"walk": "tab:green", "trot": "tab:blue"}
METRICS = ("mean_forward_speed_mps", "cot", "cv_stride_duration", "mean_abs_dcm_offset_y",
           "mean_angular_velocity", "peak_force_n")
EXTENDED = {"walk": [1.1, 1.2, 1.3, 1.4, 1.5, 1.6], "trot": [0.3, 0.4, 0.5, 0.6, 0.7, 0.8]}
# What the paper states (Methods "Normal Gait on Flat Terrain", Results on Fig. 2); it gives no
# EOTS value or CoT number in the text.
PAPER = {
    "v_des_range": {"walk": [0.3, 1.0], "trot": [0.9, 2.1]},
    "tests": "7 tests of 5 s per policy (35000 samples)",
    "eots": "marked in Fig. 2A(a) (blue bar), value not in the text",
    "extended_training_range": {"walk": [0.4, 0.5], "trot": [0.85, 0.95]},
    "statements": {
        "crossing": "the walk and trot CoT curves cross (an EOTS exists)",
        "cv": "the CV of stride duration is reduced by the change of gait",
        "dcm": "switching gaits reduces the lateral DCM offset",
        "angular": "switching gaits decreases the body angular velocity",
        "extended": "extended gaits: CoT rises faster away from the trained speeds (higher "
                    "curvature than the normal gaits)",
    },
}


# --------------------------------------------------------------------------------- the policies


def resolve_policies(paths) -> dict:
    """{gait: Path or None (missing)} from the --policy list, or the shipped defaults."""
    from dt_drake.envs import FLAT_TERRAIN_ID
    from dt_drake.builders.policy import load_policy

    if not paths:
        shipped = {g: data.path(p) for g, p in c.FLAT_POLICIES.items()}
        return {g: (p if p.exists() else None) for g, p in shipped.items()}
    found = {g: None for g in GAITS}
    for path in map(Path, paths):
        if not path.exists():
            raise ConfigError(f"--policy: not found: {path}")
        policy = load_policy(path)
        if policy.env_id != FLAT_TERRAIN_ID:
            raise ConfigError(f"--policy: {path} is a {policy.env_id} policy; cot-speed needs "
                              f"{FLAT_TERRAIN_ID} (walk or trot)")
        gait = policy.env_config.scenario.cpg.gait
        if gait not in GAITS:
            raise ConfigError(f"--policy: {path} has cpg.gait {gait!r}; expected walk or trot")
        if found[gait] is not None:
            raise ConfigError(f"--policy: two {gait} policies ({found[gait]}, {path})")
        found[gait] = path
    return found


def extended_speeds(gait: str, quick: bool = False) -> list[float]:
    return EXTENDED[gait][::2] if quick else EXTENDED[gait]


def speeds_of(v_des_range, n: int = SPEEDS) -> list[float]:
    lo, hi = map(float, v_des_range)
    return [round(float(v), 6) for v in np.linspace(lo, hi, n)]


# ------------------------------------------------------------------------------------- fitting


def fit_cot(points) -> dict | None:
    """Second-order least-squares fit CoT = a2 v^2 + a1 v + a0 of (speed, CoT) points;
    None with fewer than 3 distinct speeds."""
    pts = [(float(v), float(y)) for v, y in points if v is not None and y is not None
           and np.isfinite(v) and np.isfinite(y)]
    if len({round(v, 9) for v, _ in pts}) < 3:
        return None
    v, y = np.array(pts).T
    coeffs = np.polyfit(v, y, 2)
    residual = y - np.polyval(coeffs, v)
    return {"coefficients": [float(a) for a in coeffs], "points": len(pts),
            "speed_range": [float(v.min()), float(v.max())],
            "rms_residual": float(np.sqrt(np.mean(residual ** 2)))}


def eots(walk_fit: dict | None, trot_fit: dict | None) -> dict:
    """Where the walk and trot CoT fits cross, walk cheaper below and trot cheaper above, inside
    [lowest, highest] speed either gait reached; a statement when there is none."""
    if walk_fit is None or trot_fit is None:
        missing = [g for g, f in (("walk", walk_fit), ("trot", trot_fit)) if f is None]
        return {"speed_mps": None, "status": "one_gait",
                "statement": f"no EOTS: no CoT fit for {' and '.join(missing)} (only "
                             f"{'no gait' if len(missing) == 2 else 'one gait'} available)"}
    lo = min(walk_fit["speed_range"][0], trot_fit["speed_range"][0])
    hi = max(walk_fit["speed_range"][1], trot_fit["speed_range"][1])
    diff = np.polysub(walk_fit["coefficients"], trot_fit["coefficients"])
    roots = [float(r.real) for r in np.roots(diff) if abs(r.imag) < 1e-9] if np.any(diff) else []
    inside = sorted(r for r in roots if lo <= r <= hi)
    rising = [r for r in inside if np.polyval(np.polyder(diff), r) > 0]
    out = {"range_mps": [lo, hi], "crossings_mps": inside}
    if rising:
        # the crossing nearest the gap between the walk's top and the trot's bottom speed
        mid = 0.5 * (walk_fit["speed_range"][1] + trot_fit["speed_range"][0])
        v = min(rising, key=lambda r: abs(r - mid))
        cot = float(np.polyval(walk_fit["coefficients"], v))
        return {**out, "speed_mps": v, "cot": cot, "status": "crossing",
                "statement": f"EOTS {v:.2f} m/s (CoT {cot:.2f}): the walk's fit is cheaper below, "
                             "the trot's above"}
    why = ("the fits cross only where the trot is the cheaper gait below"
           if inside else "the fits do not cross")
    return {**out, "speed_mps": None, "status": "no_crossing",
            "statement": f"no EOTS in [{lo:.2f}, {hi:.2f}] m/s: {why} "
                         f"({'walk' if np.polyval(diff, 0.5 * (lo + hi)) < 0 else 'trot'} "
                         "cheaper at mid-range)"}


# ----------------------------------------------------------------------------------- measuring


def extended_step_length(trained: float, v_des: float, v_des_range) -> float:
    """The step length of an extended gait at v_des: the trained one scaled by v_des over the
    nearer edge of the trained range."""
    lo, hi = map(float, v_des_range)
    return trained * v_des / (hi if v_des > hi else lo)


def measure(path, speeds, settings: c.Settings, episodes: int, time_step: float,
            step_length=None) -> list[dict]:
    """One entry per commanded speed: per-episode values and their stats; `step_length(v)`, when
    given, sets the pattern formation's step length at commanded speed v."""
    rows = []
    duration = QUICK_DURATION_S if settings.quick else DURATION_S
    for v in speeds:
        changes = {"episode.v_des": float(v), "episode.duration": duration}
        if step_length is not None:
            changes["scenario.pattern.step_length"] = float(step_length(v))
        ev = c.evaluate(path, c.Settings(seed=settings.seed, workers=settings.workers), episodes,
                        time_step, changes)
        eps = [{"seed": e["seed"], "v_des": e.get("v_des"), "fell": bool(e.get("fell")),
                "termination_reason": e.get("termination_reason"),
                **{k: e.get(k) for k in METRICS}} for e in ev["episodes"]]
        standing = [e for e in eps if not e["fell"]]
        rows.append({"v_des": v, "episodes": len(eps), "falls": len(eps) - len(standing),
                     **({"step_length_m": round(step_length(v), 6)} if step_length else {}),
                     **{k: c.stat(e[k] for e in standing) for k in METRICS},
                     "per_episode": eps})
    return rows


def _points(rows) -> list:
    return [(e["mean_forward_speed_mps"], e["cot"]) for r in rows for e in r["per_episode"]
            if not e["fell"]]


def _nearest(rows, speed: float | None, which: str):
    """The per-speed row of a gait whose achieved speed is nearest `speed` (None: the walk's
    fastest / the trot's slowest, `which`)."""
    done = [r for r in rows if r["mean_forward_speed_mps"] is not None]
    if not done:
        return None
    if speed is None:
        key = (lambda r: -r["mean_forward_speed_mps"]["mean"]) if which == "walk" else \
            (lambda r: r["mean_forward_speed_mps"]["mean"])
        return min(done, key=key)
    return min(done, key=lambda r: abs(r["mean_forward_speed_mps"]["mean"] - speed))


def _statements(gaits: dict, transition: dict, extended: dict | None) -> list[dict]:
    st = PAPER["statements"]
    have = all(gaits[g]["status"] == "present" for g in GAITS)
    out = [{"statement": st["crossing"], "paper": "yes",
            "holds": None if transition["status"] == "one_gait"
            else transition["status"] == "crossing"}]
    for key, metric in (("cv", "cv_stride_duration"), ("dcm", "mean_abs_dcm_offset_y"),
                        ("angular", "mean_angular_velocity")):
        holds, where = None, ""
        if have:
            w = _nearest(gaits["walk"]["speeds"], transition.get("speed_mps"), "walk")
            t = _nearest(gaits["trot"]["speeds"], transition.get("speed_mps"), "trot")
            if w and t and w[metric] and t[metric]:
                holds = t[metric]["mean"] < w[metric]["mean"]
                where = (f" (walk {w[metric]['mean']:.3g} at v_des {w['v_des']:g}, trot "
                         f"{t[metric]['mean']:.3g} at v_des {t['v_des']:g})")
        out.append({"statement": st[key] + where, "paper": "yes", "holds": holds})
    if extended is not None:
        for g in GAITS:
            e = extended.get(g)
            holds = None
            if e and e.get("fit") and gaits[g].get("fit"):
                holds = e["fit"]["coefficients"][0] > gaits[g]["fit"]["coefficients"][0]
            out.append({"statement": f"{st['extended']}: {g}", "paper": "yes", "holds": holds})
    return out


def run(out_dir, policies=None, settings: c.Settings | None = None,
        extended: bool = False) -> dict:
    """results.json, results.md, fig2a.png, fig2b.png (and fig2c.png with `extended`)."""
    from dt_drake.builders.policy import load_policy

    settings = settings or c.Settings()
    out = c.prepare_out(out_dir)
    found = resolve_policies(policies)
    episodes = settings.n_episodes(EPISODES, QUICK_EPISODES)
    gaits, ext = {}, ({} if extended else None)
    for gait in GAITS:
        path = found[gait]
        if path is None:
            gaits[gait] = {"status": "missing", "path": c.FLAT_POLICIES[gait],
                           "paper_v_des_range": PAPER["v_des_range"][gait]}
            continue
        policy = load_policy(path)
        trained_step = policy.env_config.scenario.plant_config.time_step
        time_step = settings.physics_step(quick=trained_step)
        v_range = list(policy.env_config.episode.v_des_range)
        rows = measure(path, speeds_of(v_range), settings, episodes, time_step)
        gaits[gait] = {"status": "present", "path": c.rel(path), "v_des_range": v_range,
                       "paper_v_des_range": PAPER["v_des_range"][gait],
                       "physics_step_s": time_step, "trained_physics_step_s": trained_step,
                       "episodes_per_speed": episodes, "speeds": rows,
                       "fit": fit_cot(_points(rows))}
        if extended:
            trained_length = policy.env_config.scenario.pattern.step_length
            erows = measure(path, extended_speeds(gait, settings.quick), settings, episodes,
                            time_step, step_length=lambda v: extended_step_length(
                                trained_length, v, v_range))
            ext[gait] = {"speeds": erows, "fit": fit_cot(_points(erows) + _points(rows))}
    transition = eots(gaits["walk"].get("fit"), gaits["trot"].get("fit"))
    result = {
        "experiment": NAME, "paper": "Fig. 2A-B" + (", 2C" if extended else ""),
        "quick": settings.quick, **c.stand_in_note(c.stand_in_label(settings.quick, False)),
        "seed": settings.seed,
        "episode_s": QUICK_DURATION_S if settings.quick else DURATION_S,
        "gaits": gaits, "missing": [g for g in GAITS if gaits[g]["status"] == "missing"],
        "eots": transition, "extended": ext, "paper_values": PAPER,
        "statements": _statements(gaits, transition, ext),
        "figures": ["fig2a.png", "fig2b.png"] + (["fig2c.png"] if extended else []),
    }
    c.write_json(out / "results.json", result)
    _plot_a(result, out / "fig2a.png")
    _plot_b(result, out / "fig2b.png")
    if extended:
        _plot_c(result, out / "fig2c.png")
    (out / "results.md").write_text(_markdown(result))
    return result


# ------------------------------------------------------------------------------------- figures


def _series(rows, metric):
    xs, ys, es = [], [], []
    for r in rows:
        if r["mean_forward_speed_mps"] is None or r[metric] is None:
            continue
        xs.append(r["mean_forward_speed_mps"]["mean"])
        ys.append(r[metric]["mean"])
        es.append(r[metric]["std"])
    return np.array(xs), np.array(ys), np.array(es)


def _draw_metric(ax, result, metric, label, fits=False):
    for gait in GAITS:
        g = result["gaits"][gait]
        if g["status"] != "present":
            ax.plot([], [], " ", label=f"{gait}: no policy ({g['path']})")
            continue
        x, y, e = _series(g["speeds"], metric)
        ax.errorbar(x, y, yerr=e, fmt="o", color=COLORS[gait], capsize=2, ms=4,
                    label=f"{gait} (mean ± std per v_des)")
        pts = [(ep["mean_forward_speed_mps"], ep[metric]) for r in g["speeds"]
               for ep in r["per_episode"] if not ep["fell"]
               and ep["mean_forward_speed_mps"] is not None and ep[metric] is not None]
        if pts:  # every episode that did not fall
            ax.plot(*np.array(pts).T, ".", color=COLORS[gait], alpha=0.3, ms=3)
        if fits and g.get("fit"):
            lo, hi = g["fit"]["speed_range"]
            v = np.linspace(lo, hi, 100)
            ax.plot(v, np.polyval(g["fit"]["coefficients"], v), "-", color=COLORS[gait], lw=1.5,
                    label=f"{gait} 2nd-order fit")
            span = result["eots"].get("range_mps")
            if span:
                v = np.linspace(*span, 100)
                ax.plot(v, np.polyval(g["fit"]["coefficients"], v), ":", color=COLORS[gait],
                        lw=1)
    speed = result["eots"].get("speed_mps")
    if speed is not None:
        ax.axvline(speed, color="tab:purple", lw=6, alpha=0.25, label=f"EOTS {speed:.2f} m/s")
    ax.set_xlabel("mean forward speed (m/s)")
    ax.set_ylabel(label)
    ax.legend(fontsize=7, loc="best")


def _plot_a(result, path):
    fig = c.figure(11, 4)
    axes = fig.subplots(1, 2)
    _draw_metric(axes[0], result, "cot", "Cost of Transport", fits=True)
    _draw_metric(axes[1], result, "cv_stride_duration", "CV of stride duration")
    fig.suptitle(c.labelled("Fig. 2A-style: CoT and CV of stride duration against speed "
                            f"({result['eots']['statement']})", result["stand_in_label"]),
                 fontsize=9)
    fig.savefig(path, dpi=c.DPI)


def _plot_b(result, path):
    fig = c.figure(15, 4)
    axes = fig.subplots(1, 3)
    _draw_metric(axes[0], result, "mean_abs_dcm_offset_y", "mean lateral DCM offset |y| (m)")
    _draw_metric(axes[1], result, "mean_angular_velocity", "body angular velocity (rad/s)")
    _draw_metric(axes[2], result, "peak_force_n", "peak contact force (N)")
    fig.suptitle(c.labelled("Fig. 2B-style: lateral DCM offset, angular velocity and peak force "
                            "against speed", result["stand_in_label"]), fontsize=9)
    fig.savefig(path, dpi=c.DPI)


def _plot_c(result, path):
    fig = c.figure(15, 4)
    axes = fig.subplots(1, 3)
    for gait in GAITS:
        g, e = result["gaits"][gait], (result["extended"] or {}).get(gait)
        if g["status"] != "present" or not e:
            axes[0].plot([], [], " ", label=f"{gait}: no policy")
            continue
        for rows, marker, what in ((g["speeds"], "o", "trained range"),
                                   (e["speeds"], "s", "extended")):
            for ax, metric in ((axes[0], "cot"), (axes[1], "cv_stride_duration")):
                x, y, err = _series(rows, metric)
                ax.errorbar(x, y, yerr=err, fmt=marker, color=COLORS[gait], capsize=2, ms=4,
                            mfc="none" if what == "extended" else COLORS[gait],
                            label=f"{gait}, {what}")
            axes[2].plot([r["v_des"] for r in rows], [r["falls"] / r["episodes"] for r in rows],
                         marker + "-", color=COLORS[gait], mfc="none" if what == "extended"
                         else COLORS[gait], label=f"{gait}, {what}")
        if e.get("fit"):
            lo, hi = e["fit"]["speed_range"]
            v = np.linspace(lo, hi, 100)
            axes[0].plot(v, np.polyval(e["fit"]["coefficients"], v), "--", color=COLORS[gait],
                         label=f"{gait} fit, trained + extended")
        lo, hi = g["v_des_range"]
        axes[2].axvspan(lo, hi, color=COLORS[gait], alpha=0.1)
    axes[0].set_ylabel("Cost of Transport")
    axes[1].set_ylabel("CV of stride duration")
    axes[2].set_ylabel("fraction of episodes that fell")
    axes[2].set_xlabel("commanded v_des (m/s; shaded: trained range)")
    for ax in axes[:2]:
        ax.set_xlabel("mean forward speed (m/s)")
    for ax in axes:
        ax.legend(fontsize=7, loc="best")
    fig.suptitle(c.labelled("Fig. 2C-style: gaits commanded outside their trained speed range",
                            result["stand_in_label"]), fontsize=9)
    fig.savefig(path, dpi=c.DPI)


# ------------------------------------------------------------------------------------ markdown


def _rows(rows) -> list[list[str]]:
    return [[f"{r['v_des']:.2f}", f"{r['episodes'] - r['falls']}/{r['episodes']}",
             c.fmt(r["mean_forward_speed_mps"]), c.fmt(r["cot"]),
             c.fmt(r["cv_stride_duration"], ".3f"), c.fmt(r["mean_abs_dcm_offset_y"], ".3f"),
             c.fmt(r["mean_angular_velocity"]), c.fmt(r["peak_force_n"], ".0f")]
            for r in rows]


HEADER = ["v_des (m/s)", "no fall", "speed (m/s)", "CoT", "CV stride duration",
          "DCM offset y (m)", "angular velocity (rad/s)", "peak force (N)"]


def _fit_text(fit) -> str:
    if not fit:
        return "no fit (fewer than 3 distinct speeds without a fall)"
    a2, a1, a0 = fit["coefficients"]
    return (f"CoT = {a2:.3f} v² {a1:+.3f} v {a0:+.3f} over {fit['points']} episodes, "
            f"{fit['speed_range'][0]:.2f}-{fit['speed_range'][1]:.2f} m/s, rms residual "
            f"{fit['rms_residual']:.3f}")


def _markdown(result: dict) -> str:
    lines = ["# CoT and periodicity against speed: walk and trot (paper Fig. 2)", ""]
    if result["quick"]:
        lines += ["**--quick**: one short episode per speed; a check of the pipeline, not a "
                  "measurement.", ""]
    lines += [f"Each policy at {SPEEDS} commanded speeds over its trained v_des range "
              f"(`--set episode.v_des=V`), episodes of {result['episode_s']:g} s from seed "
              f"{result['seed']}; the paper: {PAPER['tests']}.", ""]
    rows = []
    for gait in GAITS:
        g = result["gaits"][gait]
        if g["status"] == "missing":
            rows.append([gait, f"missing (`{g['path']}` not shipped)", "–",
                         f"{g['paper_v_des_range']}", "–"])
        else:
            rows.append([gait, f"`{g['path']}`", f"{g['v_des_range']}",
                         f"{g['paper_v_des_range']}",
                         f"{g['physics_step_s'] * 1e3:g} ms (trained "
                         f"{g['trained_physics_step_s'] * 1e3:g} ms), "
                         f"{g['episodes_per_speed']} episode(s) a speed"])
    lines += c.md_table(["gait", "policy", "v_des range (ours)", "v_des range (paper)",
                         "judged at"], rows)
    for gait in GAITS:
        g = result["gaits"][gait]
        if g["status"] != "present":
            continue
        lines += ["", f"## {gait}", ""]
        lines += c.md_table(HEADER, _rows(g["speeds"]))
        lines += ["", f"Fit: {_fit_text(g['fit'])}."]
    e = result["eots"]
    lines += ["", "## Energetically optimal transition speed", "",
              f"Ours: {e['statement']}. Paper: {PAPER['eots']}.", "",
              "![Fig. 2A](fig2a.png)", "", "![Fig. 2B](fig2b.png)", "",
              "The paper's statements on our numbers:", ""]
    word = {True: "yes", False: "no", None: "cannot tell"}
    lines += [f"- {s['statement']}: {word[s['holds']]} (paper: {s['paper']})"
              for s in result["statements"]]
    if result["extended"] is not None:
        lines += ["", "## Extended gaits (Fig. 2C-style)", "",
                  "Commanded outside the trained range, with the step length scaled by v_des "
                  "over the range's edge (the `step length` of each row); the paper trained at "
                  f"{PAPER['extended_training_range']['walk']} m/s (walk) and "
                  f"{PAPER['extended_training_range']['trot']} m/s (trot) and changed L_step "
                  "by hand.", ""]
        for gait in GAITS:
            x = result["extended"].get(gait)
            if not x:
                lines += [f"- {gait}: no policy.", ""]
                continue
            v = [row["v_des"] for row in x["speeds"]]
            lengths = [row["step_length_m"] for row in x["speeds"]]
            lines += [f"### {gait} at {min(v):g}-{max(v):g} m/s (step length "
                      f"{min(lengths) * 100:.1f}-{max(lengths) * 100:.1f} cm)", ""]
            lines += c.md_table(HEADER, _rows(x["speeds"]))
            lines += ["", f"Fit over trained + extended speeds: {_fit_text(x['fit'])}.", ""]
        lines += ["![Fig. 2C](fig2c.png)"]
    if result["missing"]:
        lines += ["", f"Missing policies: {', '.join(result['missing'])} (reported, not "
                  "invented)."]
    return "\n".join(lines) + "\n"


def summary(r: dict, request) -> list[str]:
    lines = [f"{gait}: " + ("missing (" + g["path"] + ")" if g["status"] == "missing" else
                            f"{len(g['speeds'])} speeds x {g['episodes_per_speed']} "
                            f"episode(s), {g['path']}") for gait, g in r["gaits"].items()]
    return lines + [r["eots"]["statement"]]


EXPERIMENT = Experiment(
    NAME, "Fig. 2A-B: CoT, CV, DCM offset, peak force against speed for the flat walk and "
    "trot, CoT fits and the EOTS; --extended: Fig. 2C",
    lambda q: run(q.out, list(q.policies) or None, q.settings, extended=q.extended), summary,
    takes=frozenset({"policy", "episodes", "time_step", "extended", "workers"}))
