"""The experiment registry (names, options, dispatch from one object per experiment) and where
the experiments' data files are found (dt_drake.experiments.data)."""

import argparse
import shutil

import pytest

from dt_drake.cli import build_parser, main
from dt_drake.core.config import ConfigError
from dt_drake.experiments import common, data, tables
from dt_drake.experiments.experiment import OPTIONS, Experiment, misused_options
from dt_drake.experiments.registry import EXPERIMENTS, MODULES
from tests.conftest import REPO

ORDER = ["table1", "gap-crossing", "hardware-course", "cot-speed", "observation-cases",
         "couplings", "reward-cases", "transition"]


def _experiment_parser() -> argparse.ArgumentParser:
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    return sub.choices["experiment"]


def test_the_cli_takes_its_names_options_and_help_from_the_registry():
    parser = _experiment_parser()
    (name,) = [a for a in parser._actions if a.dest == "name"]
    assert list(name.choices) == list(EXPERIMENTS) == ORDER
    dests = {a.dest for a in parser._actions}
    assert set(OPTIONS) <= dests and "data_root" in dests
    help_text = parser.format_help()
    for module in MODULES:  # each listed once with its module
        e = module.EXPERIMENT
        assert f"\n    {e.name} " in help_text and f"({module.__name__})" in help_text
    # The tables are one pipeline: each module only states its SweepTable.
    table_modules = [m for m in MODULES if hasattr(m, "TABLE")]
    assert [m.TABLE.name for m in table_modules] == ["observation-cases", "couplings",
                                                      "reward-cases"]
    assert all(isinstance(m.TABLE, tables.SweepTable) for m in table_modules)


def _args(name, **given):
    values = {dest: None for dest in OPTIONS} | {"extended": False, "quick": False}
    return argparse.Namespace(name=name, **(values | given))


def test_refusals_name_the_option_and_who_reads_it():
    def wrong(name, **given):
        return misused_options(EXPERIMENTS[name], _args(name, **given), EXPERIMENTS.values())

    assert wrong("table1", runs=["x"]) == [
        "--runs (only observation-cases, couplings, reward-cases, transition)"]
    assert wrong("gap-crossing", policy=["a", "b"]) == [
        "--policy more than once (only cot-speed takes one per gait)"]
    assert wrong("cot-speed", policy=["a", "b"], extended=True) == []
    assert wrong("couplings", runs=["a", "b"], time_step=0.001) == [
        "--runs more than once (a table reads one sweep folder)",
        "--time-step (a table's sweep sets its physics step)"]
    assert wrong("reward-cases", episodes=2) == ["--episodes (a table's sweep sets its episodes)"]
    assert wrong("reward-cases", episodes=2, quick=True) == []
    assert wrong("hardware-course", episodes=2, checkpoints=5, doc="d.md") == [
        "--checkpoints (only transition)", "--doc (only transition)",
        "--episodes (hardware-course is one run)"]
    assert wrong("transition", policy=["p"]) == ["--policy (it reads run folders: --runs)"]
    assert wrong("hardware-course", workers=2) == [
        "--workers (only table1, gap-crossing, cot-speed, transition)"]
    with pytest.raises(AssertionError, match="unknown options"):
        Experiment("x", "x", lambda q: {}, lambda r, q: [], takes=frozenset({"polcy"}))


def test_a_new_experiment_is_one_object(tmp_path, capsys, monkeypatch):
    """The CLI dispatches any registered Experiment: its run gets the request, its summary's
    lines are printed behind the stand-in label."""
    seen = []

    def run(request):
        seen.append(request)
        return {"stand_in_label": common.STAND_IN_QUICK, "n": len(request.policies)}

    probe = Experiment("table1", "a probe", run, lambda r, q: [f"{r['n']} policies"],
                       takes=frozenset({"policy", "episodes"}))
    monkeypatch.setitem(EXPERIMENTS, "table1", probe)
    assert main(["experiment", "table1", "--policy", "a", "--policy", "b", "--episodes", "3",
                 "--out", str(tmp_path / "o"), "--data-root", str(tmp_path)]) == 0
    (request,) = seen
    assert request.policies == ("a", "b") and request.settings.episodes == 3
    assert request.settings.seed == common.REPORT_SEED and request.out == tmp_path / "o"
    assert request.command.endswith(f"--data-root {tmp_path}")
    assert capsys.readouterr().out.splitlines()[0] == "STAND-IN (quick check): 2 policies"
    assert main(["experiment", "table1", "--time-step", "0.001"]) == 2
    assert "--time-step (only " in capsys.readouterr().err


def test_workers_hold_one_ray_for_the_whole_experiment(tmp_path, monkeypatch):
    """--workers N reaches the settings, and the CLI holds one Ray of N CPUs around the run (each
    evaluation would otherwise start its own); without it no Ray starts."""
    import ray

    seen = []

    def run(request):
        cpus = ray.cluster_resources().get("CPU") if ray.is_initialized() else None
        seen.append((request.settings.workers, cpus, request.command))
        return {}

    probe = Experiment("table1", "a probe", run, lambda r, q: [], takes=frozenset({"workers"}))
    monkeypatch.setitem(EXPERIMENTS, "table1", probe)
    for extra in ([], ["--workers", "2"]):
        assert main(["experiment", "table1", "--out", str(tmp_path), *extra]) == 0
    assert seen == [(1, None, "dt-drake experiment table1 --out " + str(tmp_path)),
                    (2, 2.0, f"dt-drake experiment table1 --workers 2 --out {tmp_path}")]
    assert not ray.is_initialized()


def test_data_files_come_from_the_data_root_first_then_the_package(tmp_path, capsys):
    # Run from the checkout, the package's data is the checkout.
    assert data.package_root() == REPO
    assert data.path(common.HARDWARE_SCENARIO) == REPO / common.HARDWARE_SCENARIO
    mine = tmp_path / "diagrams" / "gaps_hardware.yaml"
    mine.parent.mkdir()
    shutil.copy(REPO / common.HARDWARE_SCENARIO, mine)
    with data.using(tmp_path):
        assert data.path(common.HARDWARE_SCENARIO) == mine.resolve()
        assert data.rel(mine) == common.HARDWARE_SCENARIO
        # what the data root lacks comes from the package's data
        assert data.path(common.GAP_TRAIN_CONFIG) == REPO / common.GAP_TRAIN_CONFIG
        with pytest.raises(ConfigError) as error:
            data.require("training/runs/no_such_run", "transition")
        assert str(error.value).startswith("transition: training/runs/no_such_run not found under "
                                           f"{tmp_path.resolve()} or {REPO}")
    assert data.path(common.HARDWARE_SCENARIO) == REPO / common.HARDWARE_SCENARIO  # block left
    assert main(["experiment", "table1", "--quick", "--data-root", str(tmp_path / "nope"),
                 "--out", str(tmp_path / "o")]) == 2
    assert "error: --data-root: no such folder: " in capsys.readouterr().err
    assert not (tmp_path / "o").exists()
