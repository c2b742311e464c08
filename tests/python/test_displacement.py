"""A target displaced at run time (issue 8): the optimisation turns back on when the estimate becomes
poor again. target.displacement and target.displacement_time."""
import numpy as np
import pytest

from visp_active import PaperExperiment, load_config


def _run(displacement, at=6.0):
    config = load_config()
    config.scenario.displacement = np.array(displacement, dtype=float)
    config.scenario.displacement_time = at
    return PaperExperiment(config.scenario).run(progress=False)


def _after_the_jump(r, at=6.0):
    after = r.t >= at
    on = np.nonzero(after & (r.active == 1))[0]
    z = r.z_norm[after]
    peak = int(np.argmax(z))
    below = np.nonzero(z[peak:] < 0.1 * z[peak])[0]
    return (r.t[on[0]] - at if on.size else None), (r.t[after][peak + below[0]] - at if below.size else None)


@pytest.fixture(scope="module")
def aside():
    return _run([0.03, 0.0, 0.1])


@pytest.fixture(scope="module")
def away():
    return _run([0.0, 0.0, 0.1])


def test_moved_aside_and_away_the_optimisation_resumes_and_the_estimate_recovers(aside):
    # 3 cm aside and 10 cm away: nu jumps to about 0.1, above nu_switch, where the norm law resumes.
    r1, m = aside.results[1], aside.metrics()["cases"]
    t_on, t_fall = _after_the_jump(r1)
    assert t_on is not None and t_on <= 0.2
    assert t_fall is not None and t_fall <= 1.0
    assert m["2"]["z_final"] >= 5 * m["1"]["z_final"]
    for case in "34":
        assert m[case]["status"] == "completed" and m[case]["nu_final"] <= 1e-4 * m[case]["nu0"], case


def test_moved_straight_away_cases_3_and_4_converge_again(away):
    m = away.metrics()["cases"]
    for case in "1234":
        assert m[case]["status"] == "completed", m[case]["message"]
    for case in "34":
        assert m[case]["nu_final"] <= 1e-4 * m[case]["nu0"], case


# The scenario, 10 cm straight away at 6 s: nu jumps only to 0.047, below nu_switch (0.05),
# where law (4) is not used (its J_nu' grows like 1/nu). The criterion still sees the innovation;
# measured: re-entering law (4) that low (nu_switch 0.02) made the camera rush the 10 cm in 0.3 s
# while the observer lost the depth (|z| 0.28 at the end against case 2's 0.42).
LOW = "the jump leaves nu = 0.047 below nu_switch = 0.05: law (4), and so the optimisation, is not used there"


@pytest.mark.xfail(strict=True, reason=LOW)
def test_moved_straight_away_the_optimisation_resumes(away):
    t_on, t_fall = _after_the_jump(away.results[1])
    assert t_on is not None and t_on <= 0.2 and t_fall is not None and t_fall <= 1.0


@pytest.mark.xfail(strict=True, reason=LOW)
def test_moved_straight_away_case_1_estimates_better_and_converges_again(away):
    m = away.metrics()["cases"]
    assert m["2"]["z_final"] >= 5 * m["1"]["z_final"] and m["1"]["nu_final"] <= 1e-4 * m["1"]["nu0"]


def test_displacement_keys(tmp_path):
    path = tmp_path / "moved.toml"
    path.write_text("[target]\ndisplacement = [0.0, 0.0, 0.1]\ndisplacement_time = 6.0\n")
    sc = load_config(path).scenario
    np.testing.assert_array_equal(sc.displacement, [0, 0, 0.1])
    assert sc.displacement_time == 6.0
    assert np.isnan(load_config().scenario.displacement_time), "absent: the target never moves"
    for text, key in [("[target]\ndisplacement = [0.0, 0.1]\n", "target.displacement"),
                      ("[target]\ndisplacement_time = -1.0\n", "target.displacement_time")]:
        path.write_text(text)
        with pytest.raises(ValueError, match=key.replace(".", r"\.")):
            load_config(path)
