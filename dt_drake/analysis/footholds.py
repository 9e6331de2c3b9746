"""Where the feet land on a gap course: margins to the gap edges and direct registering.

The paper (Results, "Emergence of Gait Transitions in Gap Crossing Scenarios") reports that over
the gaps its robot places its hind feet where the front feet landed a stride before ("direct
registering", as cats do), which keeps its footholds predictable.  These functions measure that
on a logged episode, in plain numpy:

- `edge_margins`: signed distance of each touchdown's foot x to the nearest gap edge, negative
  when the foot's centre lies over a gap (its sphere then rests on the edge, if on anything);
- `registration_distances`: for each hind touchdown, how far (in x) it lands from the nearest
  earlier footprint of the front foot on its side (FR for RR, FL for RL);
- `foothold_report`: both over the touchdowns of the gap series, summarised.
"""

from __future__ import annotations

import numpy as np

from dt_drake.core import a1

# Touchdowns count as "on the gap series" from one platform length (the paper's 0.14 m) before
# its first gap to one after its last.
SERIES_MARGIN_M = 0.14
# A hind foot within this of a front footprint registers directly (1.5 foot diameters).
REGISTER_WITHIN_M = 0.03
# The front foot on each hind foot's side, legs FR, FL, RR, RL.
FRONT_OF = {2: 0, 3: 1}


def edge_margins(x, gaps) -> np.ndarray:
    """Signed distance (m) of each foot x to the nearest gap edge: positive on a platform,
    negative inside a gap (x_start < x < x_end).  `gaps` [(x_start, x_end)]."""
    x = np.asarray(x, dtype=float).reshape(-1)
    g = np.asarray(gaps, dtype=float).reshape(-1, 2)
    if not len(g):
        raise ValueError("edge_margins needs at least one gap")
    dist = np.min(np.abs(x[:, None] - g.reshape(1, -1)), axis=1)
    inside = ((x[:, None] > g[None, :, 0]) & (x[:, None] < g[None, :, 1])).any(axis=1)
    return np.where(inside, -dist, dist)


def registration_distances(touchdown_t, touchdown_x) -> np.ndarray:
    """Per hind touchdown, the x distance (m) to the nearest footprint that the front foot on
    its side left before it.  `touchdown_t`, `touchdown_x`: per leg (FR, FL, RR, RL) arrays of
    touchdown times and foot x; hind touchdowns with no earlier front footprint are skipped."""
    out = []
    for hind, front in FRONT_OF.items():
        ft = np.asarray(touchdown_t[front], dtype=float)
        fx = np.asarray(touchdown_x[front], dtype=float)
        for t, x in zip(np.asarray(touchdown_t[hind], float), np.asarray(touchdown_x[hind], float)):
            earlier = fx[ft < t]
            if len(earlier):
                out.append(float(np.min(np.abs(earlier - x))))
    return np.array(out)


def foothold_report(touchdown_t, touchdown_x, gaps) -> dict | None:
    """The touchdowns whose foot x lies within `SERIES_MARGIN_M` of the gap series: how many,
    the share with the foot's centre over a gap, the share within a foot radius of an edge (the
    sphere overhangs it), the median and 10th percentile of the edge margins, and the hind feet's
    registration distances (median, share within `REGISTER_WITHIN_M`).  None without gaps."""
    g = np.asarray(gaps, dtype=float).reshape(-1, 2)
    if not len(g):
        return None
    lo, hi = g[:, 0].min() - SERIES_MARGIN_M, g[:, 1].max() + SERIES_MARGIN_M
    every = [(np.asarray(t, float), np.asarray(x, float))
             for t, x in zip(touchdown_t, touchdown_x)]
    on = [(t[(x > lo) & (x < hi)], x[(x > lo) & (x < hi)]) for t, x in every]
    xs = np.concatenate([x for _, x in on])
    report = {"touchdowns": int(len(xs)), "over_gap": None, "near_edge": None,
              "edge_margin_median_m": None, "edge_margin_p10_m": None,
              "hind_registration_median_m": None, "hind_registered": None}
    if len(xs):
        m = edge_margins(xs, g)
        report.update(over_gap=float(np.mean(m < 0)),
                      near_edge=float(np.mean(np.abs(m) < a1.FOOT_RADIUS)),
                      edge_margin_median_m=float(np.median(m)),
                      edge_margin_p10_m=float(np.percentile(m, 10)))
    # Hind touchdowns on the series, against every earlier front footprint (also the run-up's).
    both = [every[leg] if leg in FRONT_OF.values() else on[leg] for leg in range(len(on))]
    reg = registration_distances([t for t, _ in both], [x for _, x in both])
    if len(reg):
        report.update(hind_registration_median_m=float(np.median(reg)),
                      hind_registered=float(np.mean(reg < REGISTER_WITHIN_M)))
    return report
