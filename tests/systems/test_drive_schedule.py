"""DriveSchedule: a scenario's scripted changes of the drive, the coupling and the pattern, due at
a time or a base x, blended over their ramps; its math, and the system in the Diagram."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from dt_drake.core import gaits
from dt_drake.diagrams.locomotion import build_locomotion_diagram
from dt_drake.core.scenario import load_scenario
from dt_drake.systems import drive_schedule as ds
from tests.conftest import scenario_file

PRONK = ("{cpg: {gait: pronk, coupling_strength: 2.0}, drive: {mu: [3, 3, 3, 3]}, "
         "pattern: {height: 0.28}}")


def test_ramps_and_couplings_blend_as_documented():
    assert ds.ramp_progress(1.0, 1.0, 0.0) == 1.0  # no ramp: at once
    assert [ds.ramp_progress(t, 1.0, 0.5) for t in (0.9, 1.0, 1.25, 1.5, 2.0)] == \
        [0.0, 0.0, 0.5, 1.0, 1.0]
    assert ds.coupling_at(("trot", 1.0), ("trot", 3.0), 0.25) == ("trot", 1.5)
    # a new gait: the old coupling fades out over the first half, the new one in over the second
    assert ds.coupling_at(("trot", 1.0), ("pronk", 2.0), 0.25) == ("trot", 0.5)
    assert ds.coupling_at(("trot", 1.0), ("pronk", 2.0), 0.75) == ("pronk", 1.0)
    assert ds.coupling_at(("trot", 1.0), ("pronk", 2.0), 1.0) == ("pronk", 2.0)


def test_targets_keep_what_a_change_does_not_name():
    scenario = load_scenario(scenario_file("flat_trot.yaml"), [
        f"schedule=[{{time: 1.0, {PRONK[1:-1]}}}, {{x: 0.5, drive: {{x_offset: [-0.05, -0.05, "
        "-0.05, -0.05]}}]"])
    (v0, c0), (v1, c1), (v2, c2) = ds.targets(scenario)
    assert c0 == ("trot", 1.0) and c1 == c2 == ("pronk", 2.0)
    np.testing.assert_array_equal(v1[:4], [3.0] * 4)  # mu changed ...
    np.testing.assert_array_equal(v1[4:12], v0[4:12])  # ... omegas kept
    assert v1[17] == 0.28 and v0[17] == 0.30  # pattern height
    np.testing.assert_array_equal(v2[:12], v1[:12])
    np.testing.assert_array_equal(v2[12:16], [-0.05] * 4)
    change = scenario.schedule[1]
    assert not ds.is_due(change, 9.0, 0.49) and ds.is_due(change, 0.0, 0.5)


def test_changes_reach_the_drive_the_coupling_and_the_pattern_in_the_diagram():
    """A change due once the base is past x = -1 m (at the start), then one at 0.3 s ramped over
    0.2 s: the drive ports, the oscillators' coupling and the pattern formation follow, the
    logged schedule port says what happened, and a fresh simulation starts from the scenario."""
    scenario = load_scenario(scenario_file("flat_trot.yaml"), [
        "duration=0.7", "schedule=[{x: -1.0, drive: {x_offset: [-0.05, -0.05, -0.05, -0.05]}}, "
        f"{{time: 0.3, ramp: 0.2, {PRONK[1:-1]}}}]"])
    d = build_locomotion_diagram(scenario, sensors=False, log_period=0.01,
                                 log_ports=("mu", "x_offset", "schedule"))
    assert d.diagram.HasOutputPort("schedule")
    assert "drive_schedule" in d.diagram.GetGraphvizString(max_depth=1)
    sim = Simulator(d.diagram)
    sim.Initialize()
    sim.AdvanceTo(0.4)
    assert d.oscillators.biases.tolist() == gaits.phase_biases("trot").tolist()  # fading out
    sim.AdvanceTo(0.7)
    context = sim.get_context()
    logs = {name: lg.FindLog(context).data().T for name, lg in d.extra["loggers"].items()}
    t = d.extra["loggers"]["mu"].FindLog(context).sample_times()
    mu = logs["mu"][:, 0]
    assert mu[t < 0.3].tolist() == [1.0] * int((t < 0.3).sum())
    # a log sample holds the drive that acted up to it: at 0.4 s the update of 0.39 s, 0.09 s
    # into the ramp from 1 to 3
    np.testing.assert_allclose(mu[np.isclose(t, 0.4)], 1.9)
    np.testing.assert_allclose(mu[t > 0.5 + 1e-9], 3.0)
    made = logs["schedule"][:, 0]
    # the x change at the first update (t = 0, after the initial sample), the timed one at 0.3 s
    assert made[0] == 0 and set(made[(t > 0) & (t < 0.3)]) == {1} and made[-1] == 2
    np.testing.assert_allclose(logs["schedule"][-1, 1:], [0.3, 1.0, gaits.GAITS.index("pronk"),
                                                          2.0, 0.05, 0.28, 0.07, 0.01])
    np.testing.assert_allclose(logs["x_offset"][-1], -0.05)
    np.testing.assert_allclose(d.oscillators.weights, gaits.coupling_weights("pronk", 2.0))
    assert d.pattern.config.height == 0.28
    Simulator(d.diagram).Initialize()  # a new run begins with the scenario's own
    assert d.oscillators.biases.tolist() == gaits.phase_biases("trot").tolist()
    assert d.pattern.config.height == pytest.approx(0.30)


def test_a_schedule_needs_the_open_loop_drive():
    from dt_drake.core.config import ConfigError

    scenario = load_scenario(scenario_file("flat_trot.yaml"), [f"schedule=[{{time: 1.0, "
                                                               f"{PRONK[1:-1]}}}]"])
    with pytest.raises(ConfigError, match="schedule: scripts the open-loop drive"):
        build_locomotion_diagram(scenario, drive="external")
