"""The update benchmark's arguments are checked before anything runs."""

import pytest

from dt_drake.training import bench_update


@pytest.mark.parametrize("args, message", [
    (["--threads", "1,x"], "--threads: expected comma-separated integers"),
    (["--policies", "eager"], "unknown wait policy 'eager'"),
    (["--runs", "0"], "--runs and --threads must be >= 1"),
])
def test_bad_arguments_name_what_is_wrong(args, message, capsys):
    with pytest.raises(SystemExit) as stop:
        bench_update.main(args)
    assert stop.value.code == 2
    assert message in capsys.readouterr().err
