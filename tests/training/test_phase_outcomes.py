"""training/phase_outcomes.py: episodes grouped by the gait nearest their phases."""

import json

import numpy as np
import pytest

from dt_drake.core import gaits
from dt_drake.analysis import metrics
from tests.conftest import training_script

po = training_script("phase_outcomes.py")


@pytest.mark.parametrize("gait", sorted(gaits.GAIT_PHASES))
def test_each_library_pattern_is_its_own_nearest_and_its_oscillator_phases_step_it(gait):
    assert po.nearest_gait(metrics.expected_relative_phases(gait)) == (gait, 0.0)
    shifted = np.asarray(gaits.gait_phases(gait)) + 1.3  # a common shift changes nothing
    np.testing.assert_allclose(po.start_touchdown_phases(shifted),
                               metrics.expected_relative_phases(gait), atol=1e-12)


def test_a_split_trot_is_a_loose_trot_and_episodes_group_by_it(tmp_path, capsys):
    gait, score = po.nearest_gait([0.0, 0.55, 0.34, 0.81])  # gap_omega_wider over the gaps
    assert gait == "trot" and score == pytest.approx(0.5 * (0.05 + 0.19))
    episodes = [
        {"touchdown_phases": {"gaps": {"phases": [0, 0.02, 0.98, 0.01]}}, "gaps_crossed": 4,
         "gaps_total": 4, "fell": False, "initial_phases": [0.0, 0.1, 0.0, 0.2]},
        {"touchdown_phases": {"gaps": {"phases": [0, 0.5, 0.5, 0.0]}}, "gaps_crossed": 1,
         "gaps_total": 4, "fell": True, "initial_phases": [0.0, np.pi, np.pi, 0.0]},
        {"touchdown_phases": {"gaps": None}, "gaps_crossed": 0, "gaps_total": 4, "fell": True,
         "initial_phases": [0.0, np.pi, np.pi, 0.0]}]
    path = tmp_path / "eval.json"
    path.write_text(json.dumps({"episodes": episodes}))
    by_gaps = {r[0]: r[1:] for r in po.rows(episodes, "gaps")}
    assert by_gaps["pronk"][:1] + by_gaps["pronk"][2:] == (1, 4, 4, 0)
    assert by_gaps["trot"][2:] == (1, 4, 1) and by_gaps["no phases over the gaps"][2:] == (0, 4, 1)
    by_start = {r[0]: r[1:] for r in po.rows(episodes, "start")}
    assert by_start["trot"][0] == 2 and by_start["trot"][2:] == (1, 8, 2)
    assert po.main([str(path)]) == 0
    assert "| pronk | 1 | 0.02 | 4 / 4 (1.00) | 0 |" in capsys.readouterr().out
