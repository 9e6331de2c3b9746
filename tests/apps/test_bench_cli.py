"""`dt-drake bench`: every case runs and the figures are consistent (no timing is asserted)."""

import json

import pytest

from dt_drake.cli import main


def test_bench_writes_cases_overhead_and_breakdown(tmp_path):
    out = tmp_path / "bench.json"
    assert main(["bench", "--runs", "2", "--seconds", "0.5", "--breakdown",
                 "--json", str(out)]) == 0
    r = json.loads(out.read_text())
    for case in ("plant", "plant_trot", "diagram", "per_tick", "sensors"):
        assert len(r[case]["samples_us"]) == 2 and r[case]["median_us_per_step"] > 0
        assert r[case]["ratio_to_plant"] == pytest.approx(
            r[case]["median_us_per_step"] / r["plant"]["median_us_per_step"])
    overhead = r["sensor_overhead"]
    assert overhead["chunks"] == 2 and overhead["seconds"] == pytest.approx(1.0)
    assert overhead["quartiles"][0] <= overhead["quartiles"][1]
    assert set(r["pull_breakdown_us"]) == {"contact", "dcm", "gap distances and flags", "lidar",
                                           "height_scan"}
    assert all(us > 0 for us in r["pull_breakdown_us"].values())


def test_bench_names_a_bad_port(capsys):
    assert main(["bench", "--runs", "1", "--seconds", "0.1", "--ports", "lidar,no_such_port"]) != 0
    err = capsys.readouterr().err
    assert "--ports" in err and "no_such_port" in err and "feet_gap_distances" in err
