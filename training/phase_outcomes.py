"""Which phase relations a gap policy crosses with: episodes of `dt-drake evaluate` grouped by the
library gait nearest their touchdown phases over the gaps (and, with --random-phases, nearest
the phases they started at), with the gaps crossed in each group.

    python training/phase_outcomes.py EVAL.json [EVAL.json ...] [--by gaps|start]

"Nearest" is the library gait whose touchdown pattern (metrics.expected_relative_phases) the
episode's mean touchdown phases in FR's stride fit best after a common shift, the stride
classifier's score (0: the pattern itself; 0.25: as far as phases can be from it); a group lists
the mean of that distance, so a loose fit reads as one.
"""

from __future__ import annotations

import argparse
import collections
import json
import sys

import numpy as np

from dt_drake.core import gaits
from dt_drake.analysis import metrics


def nearest_gait(phases) -> tuple[str, float]:
    """(gait, score) of the library gait whose relative touchdown pattern fits `phases` (FR, FL,
    RR, RL; fractions of FR's stride) best: the largest phase error after the best common shift."""
    best = ("", np.inf)
    for g in gaits.GAIT_PHASES:
        d = np.mod(np.asarray(phases, float) - metrics.expected_relative_phases(g) + 0.5, 1.0) - 0.5
        score = 0.5 * float(d.max() - d.min())
        if score < best[1]:
            best = (g, score)
    return best


def start_touchdown_phases(theta) -> np.ndarray:
    """The relative touchdown phases oscillators started at `theta` would step at (FR = 0)."""
    theta = np.asarray(theta, float)
    return np.mod(-(theta - theta[0]) / (2 * np.pi), 1.0)


def rows(episodes, by: str):
    groups = collections.defaultdict(list)
    for e in episodes:
        if by == "start":
            if "initial_phases" not in e:
                sys.exit("--by start needs episodes evaluated with --random-phases")
            key = nearest_gait(start_touchdown_phases(e["initial_phases"]))
        else:
            over = ((e.get("touchdown_phases") or {}).get("gaps") or {}).get("phases")
            key = ("no phases over the gaps", np.nan) if over is None or None in over \
                else nearest_gait(over)
        groups[key[0]].append((key[1], e))
    for name, members in sorted(groups.items(), key=lambda kv: -len(kv[1])):
        crossed = sum(e.get("gaps_crossed", 0) for _, e in members)
        total = sum(e.get("gaps_total", 0) for _, e in members)
        fit = np.nanmean([s for s, _ in members]) if name != "no phases over the gaps" else None
        yield name, len(members), fit, crossed, total, sum(bool(e.get("fell")) for _, e in members)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("evals", nargs="+", help="dt-drake evaluate --json files")
    ap.add_argument("--by", choices=("gaps", "start"), default="gaps",
                    help="group by the gait nearest the phases over the gaps (default) or at the "
                         "start")
    args = ap.parse_args(argv)
    episodes = [e for path in args.evals for e in json.load(open(path))["episodes"]]
    print(f"| nearest gait ({args.by}) | episodes | mean distance | gaps crossed | falls |")
    print("|---|---|---|---|---|")
    for name, n, fit, crossed, total, falls in rows(episodes, args.by):
        share = f"{crossed} / {total}" + (f" ({crossed / total:.2f})" if total else "")
        print(f"| {name} | {n} | {'' if fit is None else f'{fit:.2f}'} | {share} | {falls} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
