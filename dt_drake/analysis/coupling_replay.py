"""How strong must a gait's coupling be to hold its phases against a recorded drive?

A policy drives each oscillator's frequency on its own (omega, one per leg), and the gait
library's coupling pulls the phases towards the gait's pattern with w_ij r_j sin(...) (paper
eq. 1): with w_ij = 1 that pull is a few rad/s, while a trained gap policy spreads its four
omegas over the whole 40 rad/s range.  `replay` runs the recorded drive (the mu and omega rows
of an `evaluate --log` / `simulate --log` file, one per 10 ms control step) through the
oscillators alone with the gait's coupling at each strength, and `oscillator_gaits` labels each
control step's phases.  Open loop: a policy trained at that strength would drive differently;
the replay only says which strength this drive cannot override.

    python -m dt_drake.analysis.coupling_replay LOG.npz [--gait trot] [--strengths 0,1,5,10,20]
        [--dt 0.001] [--amplitude-target mu]

(`--amplitude-target sqrt_mu` for the official Isaac setting's runs; the other CPG settings are
CpgConfig's defaults, those of every shipped config.)
"""

from __future__ import annotations

import argparse

import numpy as np

from dt_drake.analysis.metrics import OTHER, oscillator_gaits
from dt_drake.core import cpg, gaits
from dt_drake.core.config import CpgConfig

CONTROL_PERIOD = 0.01  # s, one drive row
_CPG = CpgConfig()


def replay(mu, omega, start_state, gait: str, strength: float, *, dt: float = 0.001,
           config: CpgConfig = _CPG) -> np.ndarray:
    """The oscillator phases (T x 4) after each control step of the drive rows mu, omega (T x 4)
    from `start_state` (16), with `gait`'s coupling at `strength` (0: uncoupled) and its phase
    biases, integrated at `dt` with `config`'s amplitude law, target and integrator (its gait
    and strength are not read)."""
    osc = cpg.Oscillators.of(config, gait, strength, dt)
    steps = int(round(CONTROL_PERIOD / dt))
    state = np.asarray(start_state, dtype=float).copy()
    theta = np.empty((len(mu), 4))
    for k, (m, w) in enumerate(zip(np.asarray(mu, float), np.asarray(omega, float))):
        for _ in range(steps):
            state = osc.step(state, m, w)
        theta[k] = state[cpg.THETA]
    return theta


def gait_share(theta, gait: str) -> float:
    """The share of samples whose phases are `gait`'s (metrics.oscillator_gaits)."""
    labels = oscillator_gaits(theta)
    return float(np.mean([label == gait for label in labels])) if labels else float("nan")


def shares(log: dict, gait: str, strengths, **options) -> dict[float, float]:
    """{strength: share of the log's control steps in `gait`} of its drive replayed (the last
    drive row repeats the one before it and is left out)."""
    mu, omega = np.asarray(log["mu"])[:-1], np.asarray(log["omega"])[:-1]
    start = np.asarray(log["cpg_state"])[0]
    return {float(w): gait_share(replay(mu, omega, start, gait, w, **options), gait)
            for w in strengths}


def load_log(path) -> dict:
    """The drive rows and oscillator states of a --log file; ValueError naming the file and what
    is wrong with it (not there, not an .npz of arrays, an array missing or of the wrong shape)."""
    keys = ("mu", "omega", "cpg_state")
    try:
        with np.load(path, allow_pickle=False) as z:
            files = z.files
            log = {k: z[k] for k in keys if k in files}
    except (OSError, EOFError) as e:
        raise ValueError(f"{path}: cannot read it: {e}") from None
    except (AttributeError, ValueError):  # a pickle, or an .npy of one array: not an .npz
        raise ValueError(f"{path}: not an .npz file of arrays") from None
    missing = [k for k in keys if k not in log]
    if missing:
        raise ValueError(f"{path}: no {', '.join(missing)} array (an evaluate --log file has "
                         "them)")
    rows = len(log["mu"])
    shapes = {"mu": (rows, 4), "omega": (rows, 4), "cpg_state": (rows, cpg.THETA_DOT.stop)}
    wrong = [f"{k} {log[k].shape} (expected {shape})" for k, shape in shapes.items()
             if log[k].shape != shape]
    if wrong or rows < 2:
        raise ValueError(f"{path}: " + (", ".join(wrong) if wrong else
                                        f"{rows} drive row(s), at least 2 needed"))
    return log


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("log", help="an evaluate --log / simulate --log .npz with mu, omega, cpg_state")
    p.add_argument("--gait", default="trot", choices=[g for g in gaits.GAITS if g != "none"])
    p.add_argument("--strengths", default="0,1,5,10,20",
                   help="comma-separated w_ij to replay (0: uncoupled)")
    p.add_argument("--dt", type=float, default=0.001, help="integration step, s")
    p.add_argument("--amplitude-target", dest="amplitude_target",
                   choices=cpg.AMPLITUDE_TARGETS, default=_CPG.amplitude_target)
    args = p.parse_args(argv)
    try:
        strengths = [float(s) for s in args.strengths.split(",")]
    except ValueError:
        p.error(f"--strengths: expected numbers separated by commas, got {args.strengths!r}")
    if any(not np.isfinite(w) or w < 0 for w in strengths):
        p.error("--strengths: every strength must be finite and >= 0")
    if not (0 < args.dt <= CONTROL_PERIOD):
        p.error(f"--dt: must be in (0, {CONTROL_PERIOD}]")
    try:
        log = load_log(args.log)
    except ValueError as e:
        p.error(str(e))
    spread = np.median(np.ptp(log["omega"][:-1], axis=1))
    print(f"{args.log}: {len(log['mu']) - 1} control steps, median omega spread {spread:.1f} "
          f"rad/s; share of steps whose oscillators are in {args.gait} (else {OTHER}):")
    config = CpgConfig(amplitude_target=args.amplitude_target)
    for w, share in shares(log, args.gait, strengths, dt=args.dt, config=config).items():
        print(f"  w_ij {w:g}: {share:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
