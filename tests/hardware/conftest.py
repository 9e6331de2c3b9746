"""Fixtures of the hardware-bridge tests (helpers in hardware_helpers.py)."""

import pytest

from hardware_helpers import Loop


@pytest.fixture
def make_loop():
    loops = []

    def make(*args, **kwargs):
        loop = Loop(*args, **kwargs)
        loops.append(loop)
        return loop

    yield make
    for loop in loops:
        loop.close()
