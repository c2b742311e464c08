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


DISPLACEMENTS = ([0, 0, 0.1], [0.03, 0, 0.1], [0, 0.03, 0.1], [0.03, 0.03, 0.05], [0.02, 0, -0.05], [0, 0, -0.05])


@pytest.fixture(scope="module")
def moved():
    return {tuple(d): _run(d) for d in DISPLACEMENTS}


@pytest.mark.parametrize("displacement", DISPLACEMENTS, ids=str)
def test_after_the_target_moves_the_estimate_recovers_and_every_case_converges_again(moved, displacement):
    """The innovation turns the optimisation back on at once; above nu_switch the norm law (4)
    resumes, below it law (3) regulates the dominant directions of L and the camera orbits the
    target along the two weakest (active.orbit_speed): either way case 2's estimate ends at least
    5 times worse than case 1's, and cases 1, 3 and 4 converge again."""
    exp = moved[tuple(displacement)]
    m = exp.metrics()["cases"]
    t_on, t_fall = _after_the_jump(exp.results[1])
    assert t_on is not None and t_on <= 0.05, t_on
    assert t_fall is not None, "|z| never fell under 10 % of its peak after the jump"
    assert m["2"]["z_final"] >= 5 * m["1"]["z_final"], (m["2"]["z_final"], m["1"]["z_final"])
    for case in "134":
        assert m[case]["status"] == "completed" and m[case]["converged"], (case, m[case]["nu_final"] / m[case]["nu0"])


def test_the_estimate_recovers_within_1_5_s_for_at_least_5_of_the_6_displacements(moved):
    """The issue's bound, over the set (measured: all 6, the slowest [0.02, 0, -0.05] at 1.50 s;
    with active.orbit_speed 0.3 and 0.5 only 3 and 4 of them)."""
    times = {d: _after_the_jump(exp.results[1])[1] for d, exp in moved.items()}
    assert sum(t is not None and t <= 1.5 for t in times.values()) >= 5, times


def test_the_held_out_move_converges_again_without_a_speed_burst():
    """The move of the arm issue's review that the gradient excitation never recovered from (nu
    0.8 nu0 at 16 s, speeds of 4.9 m/s after it): with the bounded excitation the main task is a
    constraint of the projection and the orbit's speed is bounded, so case 1 converges again
    (under the claims' 1e-4 nu0), its estimate recovers within 1.5 s and its peak speed after the
    move is at most 1.5 times its peak before (the issue's bounds)."""
    config = load_config({"target.displacement": [0.0, -0.03, -0.04], "target.displacement_time": 6.0,
                          "simulation.duration": 16.0})
    exp = PaperExperiment(config.scenario).run(cases=[1], progress=False)
    r = exp.results[1]
    assert r.status == "completed" and r.nu[-1] <= 1e-4 * r.nu[0], r.nu[-1] / r.nu[0]
    _, t_fall = _after_the_jump(r)
    assert t_fall is not None and t_fall <= 1.5, t_fall
    speed, after = np.linalg.norm(r.u[:, :3], axis=1), r.t >= 6.0
    assert speed[after].max() <= 1.5 * speed[~after].max(), (speed[~after].max(), speed[after].max())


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
