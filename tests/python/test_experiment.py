"""The experiment's claims (issue 8) on the default scenario and over the poses users try."""
import json
import math

import numpy as np
import pytest

from visp_active import Case, CaseSimulation, InteractionMatrix, PaperExperiment, load_scenario
from visp_active.sweep import CLAIMS, check_claims, claim_poses, evaluate_pose

POSES = claim_poses()
# Measured, not hidden: at poses that start near the goal (nu0 about 0.1) with a 40 % depth
# error the active motion, made while the estimate is still poor, leaks into nu through
# J_nu(chi) - J_nu(chi_hat) and delays its decrease (see docs/method.md). strict: a fix shows up.
KNOWN_FAILURES: dict[tuple[int, str], str] = {}  # (pose, claim) -> why it fails: a strict xfail, so a fix shows


def test_default_scenario_meets_every_claim(paper):
    claims = check_claims(paper)
    assert all(claims.values()), {CLAIMS[k]: v for k, v in claims.items() if not v}


@pytest.fixture(scope="module")
def outcomes():
    return {}


def _outcome(outcomes, index):
    if index not in outcomes:
        outcomes[index] = evaluate_pose(POSES[index])
    return outcomes[index]


@pytest.mark.parametrize("claim", list(CLAIMS))
@pytest.mark.parametrize("index", range(len(POSES)), ids=lambda i: f"pose{i}")
def test_claims_over_the_poses_users_try(outcomes, request, index, claim):
    reason = KNOWN_FAILURES.get((index, claim))
    if reason:
        request.applymarker(pytest.mark.xfail(strict=True, reason=reason))
    assert _outcome(outcomes, index).claims[claim], f"{CLAIMS[claim]}: pose {POSES[index]}"


@pytest.mark.parametrize("index", range(0, len(POSES), 3), ids=lambda i: f"pose{i}")
def test_case_2_decays_at_least_at_the_rate_of_its_slowest_mode(outcomes, index):
    """Case 2 (law (3), observer, no optimisation) has no convergence claim; its rate is reported.

    Near the goal, law (3) with estimate chi_hat gives x'' = -kv x' - kp M x, M = L(chi_hat)^+ L(chi),
    whose slowest mode decays at l = (kv - sqrt(kv^2 - 4 kp mu)) / 2 for the smallest eigenvalue mu
    of M: a poor, non-uniform estimate makes mu small and case 2 slow. The reported rate over the
    last 4 s may exceed l (the slow mode has not taken over yet) but not fall short of it, but for
    the (1 + l t) factor of a critically damped mode: ln((1 + 12 l) / (1 + 8 l)) / 4 s.
    """
    m = _outcome(outcomes, index).metrics["2"]
    r = PaperExperiment(load_scenario(initial_pose=POSES[index])).run(cases=[2]).results[2]
    s, sc = r.s[-1], load_scenario()
    M = np.linalg.pinv(InteractionMatrix.compute(s, r.chi_hat[-1])) @ InteractionMatrix.compute(s, r.chi[-1])
    mu = float(np.linalg.eigvals(M).real.min())
    slowest = (sc.kv - math.sqrt(max(0.0, sc.kv**2 - 4 * sc.kp * mu))) / 2
    assert m["nu_decay_rate"] >= slowest - math.log((1 + 12 * slowest) / (1 + 8 * slowest)) / 4 - 1e-3


def test_the_papers_idle_norm_law_keeps_nu_monotone_after_the_norm_phase():
    """switching.align_when_inactive defaults to false, the paper's structure (issue 8: over the 24
    poses nu monotone after the norm phase at 24 poses against 22, median final |z| 1.4e-4 against
    7.0e-4, before the swirl penalty). At +-30 deg about the optical axis the optimisation ends with
    nu rising; the idle norm law, its null space damped and kept from swirling (active.k_e), brings
    it down before the alignment."""
    sc = load_scenario(initial_pose=[0, 0, 0.6, 0, 0, 30])
    paper = PaperExperiment(sc).run(cases=[1]).results[1]
    assert np.all(np.diff(paper.nu[paper.after_norm_phase()]) <= 0)
    assert paper.t_classical > paper.t_switch and not paper.alignment_forced


def test_metrics_document(paper, tmp_path):
    paths = paper.save(tmp_path)
    doc = json.loads(paths["metrics.json"].read_text())
    assert doc["mode"] == "geometric" and doc["dt"] == 0.001 and doc["duration"] == 12.0
    keys = {"name", "nu0", "nu_final", "t_nu_1pct", "z0", "z_final", "t_z_10pct", "t_switch", "v_max", "w_max",
            "status", "nu_decay_rate"}
    for c in "1234":
        assert keys <= doc["cases"][c].keys()
    assert doc["cases"]["4"]["z0"] == 0 and doc["cases"]["4"]["t_z_10pct"] == 0
    assert doc["cases"]["2"]["t_switch"] is None and doc["cases"]["1"]["t_switch"] > 0
    header = paths["cases.csv"].read_text().splitlines()[0].split(",")
    assert header[:6] == ["case", "t", "nu", "z_norm", "phase", "active"]
    rows = np.loadtxt(paths["cases.csv"], delimiter=",", skiprows=1)
    assert rows.shape[0] == sum(len(r.t) for r in paper.results.values())
    for c, r in paper.results.items():  # the shortest text that reads back as the same double: exact
        mine = rows[rows[:, 0] == c]
        expected = np.column_stack([r.t, r.nu, r.z_norm, r.phase, r.active, r.nu_true, r.frame, r.u])
        np.testing.assert_array_equal(mine[:, 1:], expected)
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
