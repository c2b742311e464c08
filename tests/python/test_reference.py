"""Numbers that a refactor must not move: the default scenario's metrics in both modes (issue 7)."""
import json

import pytest

from reference import MODES, PATH, differences, measure


@pytest.mark.parametrize("mode", MODES)
def test_default_scenario_metrics_are_unchanged(mode):
    # 1e-9 relative: the loop is deterministic, so only a reordering of floating-point operations may
    # move a number, by rounding; anything larger is a change of behaviour.
    reference = json.loads(PATH.read_text())[mode]
    assert differences(reference, measure(mode), rel=1e-9) == []
