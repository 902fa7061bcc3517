import math

import pytest

from rl2.nav.cmd_watchdog import CmdWatchdog


def test_watchdog_stops_after_timeout():
    w = CmdWatchdog(0.5)
    assert w.command(0.0) == (0.0, 0.0)
    assert w.receive(0.4, 0.1, 1.0)
    assert w.command(1.3) == (0.4, 0.1)
    assert w.command(1.6) == (0.0, 0.0)
    assert w.timeouts == 1
    assert w.command(2.0) == (0.0, 0.0) and w.timeouts == 1


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_commands_stop(bad):
    w = CmdWatchdog(0.5)
    w.receive(0.4, 0.0, 0.0)
    assert not w.receive(bad, 0.0, 0.1)
    assert w.command(0.2) == (0.0, 0.0)
    assert w.rejected == 1


def test_bad_timeout():
    with pytest.raises(ValueError):
        CmdWatchdog(0.0)
