"""The paper's experiment (issue 2's "Done when") on the default scenario and on other poses."""
import json

import numpy as np
import pytest

from visp_active import Case, CaseSimulation, InteractionMatrix, PaperExperiment, load_scenario
from visp_active.sweep import CLAIMS, check_claims, evaluate_pose, user_poses


def test_default_scenario_meets_the_paper_claims(paper):
    claims = check_claims(paper)
    assert all(claims.values()), {CLAIMS[k]: v for k, v in claims.items() if not v}


# Claims that do not hold at every pose a user would try, with the measured cause. strict: a fix shows up.
ROLL_ONLY = ("pure rotation about the optical axis: by symmetry v_x = v_y = 0 and grad sigma^2 = 2 Q u has no "
             "lateral component, so the gradient ascent never leaves the symmetric saddle (no excitation)")
LEAK = ("small nu0 with a large depth error: the active acceleration leaks into nu through the wrong depth, "
        "(J_nu(chi) - J_nu(chi_hat)) P r, and the fixed gains leave no margin (t1/t4 measured 1.27-1.35)")
KNOWN_FAILURES = {
    (0, "fast_estimation"): ROLL_ONLY, (0, "better_estimate"): ROLL_ONLY,
    (1, "fast_estimation"): ROLL_ONLY, (1, "better_estimate"): ROLL_ONLY,
    (2, "fast_servo"): LEAK, (3, "fast_servo"): LEAK, (8, "fast_servo"): LEAK, (10, "fast_servo"): LEAK,
    (14, "fast_servo"): LEAK,
}
POSES = user_poses()


@pytest.fixture(scope="module")
def outcomes():
    return {}


def _outcome(outcomes, index):
    if index not in outcomes:
        outcomes[index] = evaluate_pose(POSES[index])
    return outcomes[index]


@pytest.mark.parametrize("claim", [c for c in CLAIMS if c != "all_converge"])
@pytest.mark.parametrize("index", range(len(POSES)), ids=lambda i: f"pose{i}")
def test_claims_over_user_poses(outcomes, request, index, claim):
    reason = KNOWN_FAILURES.get((index, claim))
    if reason:
        request.applymarker(pytest.mark.xfail(strict=True, reason=reason))
    assert _outcome(outcomes, index).claims[claim], f"{CLAIMS[claim]}: pose {POSES[index]}"


@pytest.mark.parametrize("index", range(len(POSES)), ids=lambda i: f"pose{i}")
def test_cases_1_3_4_converge_at_every_user_pose(outcomes, index):
    m = _outcome(outcomes, index).metrics
    for case in "134":
        assert m[case]["status"] == "completed", m[case]["message"]
        assert m[case]["nu_final"] <= 1e-4 * m[case]["nu0"], f"case {case} at {POSES[index]}"


@pytest.mark.parametrize("index", range(len(POSES)), ids=lambda i: f"pose{i}")
def test_case_2_is_slow_only_where_its_estimate_leaves_a_slow_mode(outcomes, index):
    """Case 2 (law (3), observer, no optimisation) converges to 1e-4 within 12 s at about half the poses.

    Near the goal, law (3) with estimate chi_hat gives x'' = -kv x' - kp M x, M = L(chi_hat)^+ L(chi):
    its slowest rate is about kp mu_min / kv = mu_min for the smallest eigenvalue mu_min of M. A poor,
    non-uniform final estimate makes M nearly singular. If case 2 misses 1e-4 with a well-conditioned M
    (mu_min >= 0.5, time constant under 2 s), law (3) itself is wrong.
    """
    m = _outcome(outcomes, index).metrics["2"]
    if m["nu_final"] <= 1e-4 * m["nu0"]:
        return
    r = PaperExperiment(load_scenario(initial_pose=POSES[index])).run(cases=[2]).results[2]
    s = r.s[-1]
    M = np.linalg.pinv(InteractionMatrix.compute(s, r.chi_hat[-1])) @ InteractionMatrix.compute(s, r.chi[-1])
    assert np.linalg.eigvals(M).real.min() < 0.5


def test_bare_damping_diverges_where_alignment_holds():
    """Why switching.align_when_inactive defaults to true: with the bare damping r = -k k_d u after the
    active term turns off, the norm task's free error directions swirl and the camera diverges here."""
    pose = [0.02, 0.05, 0.8, -20, 5, -30]
    sc = load_scenario(initial_pose=pose)
    assert CaseSimulation(sc, Case.ACTIVE).run().status == "completed"
    sc.align_when_inactive = False
    assert CaseSimulation(sc, Case.ACTIVE).run().status != "completed"


def test_metrics_document(paper, tmp_path):
    paths = paper.save(tmp_path)
    doc = json.loads(paths["metrics.json"].read_text())
    assert doc["mode"] == "geometric" and doc["dt"] == 0.001 and doc["duration"] == 12.0
    keys = {"name", "nu0", "nu_final", "t_nu_1pct", "z0", "z_final", "t_z_10pct", "t_switch", "v_max", "w_max",
            "status"}
    for c in "1234":
        assert keys <= doc["cases"][c].keys()
    assert doc["cases"]["4"]["z0"] == 0 and doc["cases"]["4"]["t_z_10pct"] == 0
    assert doc["cases"]["2"]["t_switch"] is None and doc["cases"]["1"]["t_switch"] > 0
    header = paths["cases.csv"].read_text().splitlines()[0].split(",")
    assert header[:6] == ["case", "t", "nu", "z_norm", "phase", "active"]
    rows = np.loadtxt(paths["cases.csv"], delimiter=",", skiprows=1)
    assert rows.shape[0] == sum(len(r.t) for r in paper.results.values())
    np.testing.assert_allclose(rows[rows[:, 0] == 1, 2], paper.results[1].nu, rtol=1e-8)  # %.9e in the file
    assert paths["fig1.png"].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_results_match_a_direct_simulation(paper):
    # The threaded run() gives the same numbers as one CaseSimulation: no shared state between cases.
    log = CaseSimulation(paper.scenario, Case.OBSERVER).run()
    np.testing.assert_array_equal(log.nu, paper.results[2].nu)


def test_active_term_only_during_the_norm_phase(paper):
    r = paper.results[1]
    assert r.active.any()
    assert not r.active[r.after_norm_phase()].any()
    for c in (2, 3, 4):
        assert not paper.results[c].active.any()


def test_bad_arguments():
    with pytest.raises(ValueError, match="mode"):
        PaperExperiment(mode="holographic")
    with pytest.raises(ValueError, match="case"):
        PaperExperiment().run(cases=[5])
    with pytest.raises(RuntimeError, match="run"):
        PaperExperiment().metrics()
