"""A study's summary (issue 18): intervals, paired ratios, the claims, figures by factor, report.html,
and the journal's one name for the scenario. Most studies here are synthetic (bench.synthetic_study:
valid records made without running them), so each test takes a second or two."""
import json
import re
import shutil

import matplotlib.colors
import numpy as np
import pandas as pd
import pytest
from PIL import Image

from figure_check import clipped_text, overlapping_text, small_text
from report_check import check_report, open_in_browser, shows
from visp_active import ConfigError, PaperExperiment, Study, StudySpec, bench
from visp_active.analysis import figures, stats, summary
from visp_active.analysis.report import SCREEN_PX
from visp_active.analysis.claims import claim_lines
from visp_active.cli import main
from visp_active.studies.journal import read_journal
from visp_active.sweep import CLAIMS, FLOOR_BAND, FLOOR_CLAIMS, check_claims

BOX = {"low": [-0.05, -0.05, 0.55, -20, -20, -45], "high": [0.05, 0.05, 0.8, 20, 20, 45]}
SMALL = {"study": {"scenarios": 40, "seed": 7, "cases": [1, 2, 3, 4]}, "base": {"simulation.duration": 12.0},
         "vary": {"poses.initial": BOX, "observer.alpha": {"values": [250.0, 500.0, 1000.0]}}}


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    """A 40-scenario synthetic study folder, summarized once; copied by the tests that write."""
    out = tmp_path_factory.mktemp("synthetic") / "study"
    bench.synthetic_study(out, SMALL)
    assert main(["summarize", str(out)]) == 0
    return out


def _copy(synthetic, tmp_path):
    out = tmp_path / "study"
    shutil.copytree(synthetic, out)
    return out


def test_every_fraction_and_quantile_has_its_interval_and_the_summary_is_reproducible(synthetic, tmp_path):
    doc = json.loads((synthetic / "summary.json").read_text())
    df = pd.read_parquet(synthetic / "runs.parquet")
    for case, c in doc["cases"].items():
        rows = df[df["case"] == int(case)]
        n = len(rows)
        for flag in ("converged", "reached_1e-4"):
            k = int(rows[flag].sum())
            assert c[flag] == k / n and c[f"{flag}_ci"] == list(stats.wilson(k, n))
        for status, count in c["status"].items():
            assert c["status_ci"][status] == list(stats.wilson(count, n))
        for metric in ("t_nu_1pct", "t_z_10pct", "nu_final_rel", "z_final"):
            values = rows[metric].fillna(doc["duration"]) if metric.startswith("t_") else rows[metric].dropna()
            d = c[metric]
            assert d["n"] == len(values) and d["median"] == pytest.approx(np.median(values), rel=1e-12)
            for q in ("median", "p5", "p95"):
                low, high = d[f"{q}_ci"]
                assert low <= d[q] <= high, (case, metric, q)
    # the same records, summarized again elsewhere: the same bytes (the bootstrap's seeds are fixed)
    again = _copy(synthetic, tmp_path)
    assert main(["summarize", str(again)]) == 0
    assert (again / "summary.json").read_bytes() == (synthetic / "summary.json").read_bytes()


def test_paired_ratios_are_the_per_scenario_ratios_of_the_table(synthetic):
    doc = json.loads((synthetic / "summary.json").read_text())
    df = pd.read_parquet(synthetic / "runs.parquet").set_index(["case", "scenario"])
    t = df["t_nu_1pct"].fillna(doc["duration"])  # never = the duration, as in the medians
    ratio = (t[1] / t[4]).to_numpy()
    paired = doc["paired"]["t_nu_1pct_1_over_4"]
    assert paired["ratio"]["median"] == pytest.approx(np.median(ratio), rel=1e-12)
    assert (paired["below"], paired["above"]) == (int(np.sum(ratio < 1)), int(np.sum(ratio > 1)))
    z = (df["z_final"][2] / df["z_final"][1]).to_numpy()
    assert doc["paired"]["z_final_2_over_1"]["ratio"]["median"] == pytest.approx(np.median(z), rel=1e-12)
    assert doc["paired"]["z_final_2_over_1"]["sign_test_p"] == stats.sign_test(df["z_final"][2] - df["z_final"][1])


def test_the_console_prints_the_intervals(synthetic, tmp_path, capsys):
    out = _copy(synthetic, tmp_path)
    assert main(["summarize", str(out)]) == 0
    console = capsys.readouterr().out
    doc = json.loads((out / "summary.json").read_text())
    converged = next(line for line in console.splitlines() if line.startswith("converged "))
    c = doc["cases"]["2"]
    low, high = c["converged_ci"]
    assert f"{100 * c['converged']:.1f}% [{100 * low:.1f}, {100 * high:.1f}]" == re.split(r"\s{2,}", converged)[2]
    assert "case 1's t_nu_1pct over case 4's" in console and "sign test p" in console


def test_the_spearman_correlation_is_pandas_rank_correlation():
    rng = np.random.default_rng(0)
    for _ in range(300):
        n = int(rng.integers(0, 30))
        a = pd.Series(rng.integers(0, 5, n).astype(float))  # ties
        b = pd.Series(rng.normal(size=n))
        a[rng.random(n) < 0.2] = np.nan
        ok = a.notna() & b.notna()
        expected = (None if ok.sum() < 3 or a[ok].nunique() < 2 or b[ok].nunique() < 2
                    else a[ok].rank().corr(b[ok].rank()))
        got = summary._spearman(a, b)
        assert (got is None) == (expected is None)
        if got is not None:
            assert got == pytest.approx(expected, rel=1e-12, abs=1e-15)  # two orders of the same sums


# --- the claims -------------------------------------------------------------------------------------
def test_the_claims_of_a_study_are_check_claims_of_its_scenarios_run_alone(tmp_path, capsys):
    spec = {"study": {"scenarios": 4, "seed": 3}, "base": {"simulation.duration": 4.0}, "vary": {"poses.initial": BOX}}
    study = Study.from_spec(spec).run(out=tmp_path / "out", workers=1)  # records only: no series kept
    claims = study.claims()
    s = StudySpec.from_dict(spec)
    alone = {}
    for i in range(s.total):
        scenario = s.config(i).scenario
        scenario.record_every = 1  # alone, with every step of the series
        exp = PaperExperiment(scenario).run(progress=False)
        alone[i] = check_claims(exp)
        r1 = exp.results[1]
        tail = r1.nu[r1.after_norm_phase()]  # what "monotone" is about, from the series itself
        monotone = tail.size > 0 and bool(np.all(np.diff(tail) <= 0))
        assert exp.metrics()["cases"]["1"]["nu_monotone_after_norm"] == monotone
    outcomes = set()
    for key in CLAIMS:
        assert claims[key]["evaluable"] == s.total and claims[key]["not_evaluable"] == 0, key
        assert claims[key]["not_met"] == [i for i in range(s.total) if not alone[i][key]], key
        assert claims[key]["met"] == sum(alone[i][key] for i in range(s.total))
        outcomes |= {alone[i][key] for i in range(s.total)}
    assert outcomes == {True, False}, "the test needs claims met and claims not met"
    assert main(["summarize", str(tmp_path / "out"), "--claims"]) == 0
    console = capsys.readouterr().out
    doc = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert doc["claims"] == claims
    for key, c in claims.items():
        line = next(x for x in console.splitlines() if x.strip().startswith(key))
        low, high = c["fraction_ci"]
        assert f"{100 * c['fraction']:.1f}% [{100 * low:.1f}, {100 * high:.1f}] of {s.total}" in line, line


def test_an_image_study_tells_every_claim_against_the_detectors_floor_and_stops_at_it(tmp_path, capsys):
    # a 30 Hz camera: nu settles at the detector's floor, far above 1e-4 nu0
    spec = {"study": {"scenarios": 3, "seed": 26, "mode": "image", "early_stop": True},
            "base": {"camera.rate": 30.0}, "vary": {"poses.initial": BOX}}
    study = Study.from_spec(spec).run(out=tmp_path / "out", workers=1)
    claims = study.claims()
    for key in CLAIMS:
        assert claims[key]["evaluable"] == 3, (key, claims[key]["why_not"])
        if key in FLOOR_CLAIMS:
            assert claims[key]["nu_floor"]["min"] > 0, "image mode's thresholds are in its floor"
    cases = [m for r in study.records.values() for m in r["cases"].values()]
    assert all(m["nu_final"] > 1e-4 * m["nu0"] for m in cases), "the geometric threshold lies under the floor"
    assert all(m["nu_final"] <= FLOOR_BAND * m["nu_floor"] for m in cases if m["early_stop"])
    assert sum(m["early_stop"] for m in cases) >= len(cases) / 2, [m["t_end"] for m in cases]
    assert main(["summarize", str(tmp_path / "out"), "--claims"]) == 0
    assert re.search(r"cases_1_3_4_converge .* nu_floor \d", capsys.readouterr().out), "the console states the floor"


def test_a_claim_whose_cases_did_not_run_is_not_evaluable(synthetic, tmp_path, capsys):
    spec = {**SMALL, "study": {**SMALL["study"], "scenarios": 6, "cases": [1, 2]}}
    out = tmp_path / "study"
    bench.synthetic_study(out, spec)
    assert main(["summarize", str(out), "--claims"]) == 0
    console = capsys.readouterr().out
    claims = json.loads((out / "summary.json").read_text())["claims"]
    assert claims["fast_servo"]["evaluable"] == 0 and "case 4" in claims["fast_servo"]["why_not"]
    assert "cases 3, 4" in claims["cases_1_3_4_converge"]["why_not"]
    assert claims["better_estimate"]["evaluable"] == 6
    assert claims["monotone"]["evaluable"] == 6, "from each record's nu_rise_after_norm"
    assert re.search(r"fast_servo\s+not evaluable: needs case 4, which this study did not run", console), console


@pytest.mark.parametrize("field, claims_reading_it", [("nu_rise_after_norm", ("monotone",)),
                                                      ("nu_floor", FLOOR_CLAIMS)])
def test_a_claim_is_not_evaluable_from_records_written_before_a_metric_it_reads(synthetic, tmp_path, capsys, field,
                                                                                claims_reading_it):
    out = _copy(synthetic, tmp_path)
    lines = []
    for line in (out / "runs.jsonl").read_text().splitlines():
        record = json.loads(line)
        for m in record["cases"].values():
            del m[field]
        lines.append(json.dumps(record))
    (out / "runs.jsonl").write_text("\n".join(lines) + "\n")
    assert main(["summarize", str(out), "--claims"]) == 0
    console = capsys.readouterr().out
    claims = json.loads((out / "summary.json").read_text())["claims"]
    for key in CLAIMS:
        if key in claims_reading_it:
            assert claims[key]["evaluable"] == 0 and f"metrics without {field}" in claims[key]["why_not"]
            assert re.search(rf"{key}\s+not evaluable: metrics without {field}", console), console
        else:
            assert claims[key]["evaluable"] == 40, "the other claims are told as before"


def test_the_console_lists_the_first_scenarios_not_meeting_a_claim_and_counts_the_rest():
    claims = {"fast_servo": {"evaluable": 50, "met": 20, "fraction": 0.4, "fraction_ci": list(stats.wilson(20, 50)),
                             "not_met": list(range(30)), "not_evaluable": 0, "why_not": None}}
    line, = claim_lines(claims)
    assert ", ".join(map(str, range(20))) + " and 10 more (all in summary.json)" in line


# --- the figure -------------------------------------------------------------------------------------
LAYOUTS = {
    "per case": (SMALL, None),
    "by a list of values": (SMALL, "observer.alpha"),
    "by the quartiles of a vector's component": (SMALL, "poses.initial[2]"),
    "two cases, long key names": ({"study": {"scenarios": 12, "seed": 1, "cases": [1, 2]},
                                   "base": {"simulation.duration": 6.0},
                                   "vary": {"control.max_translation_speed": {"low": 0.2, "high": 0.6},
                                            "switching.align_when_inactive": {"values": [True, False]}}},
                                  "control.max_translation_speed"),
    "a list of vectors": ({"study": {"scenarios": 6, "seed": 1, "cases": [1, 3, 4]}, "base": {},
                          "vary": {"poses.initial": {"values": [[0.02, 0.0, 0.6, 0, 10, 20],
                                                                [0.0, 0.02, 0.6, 10, 0, 20]]}}},
                         "poses.initial"),
}


@pytest.mark.parametrize("layout", list(LAYOUTS))
def test_no_text_is_cut_and_every_text_is_readable_at_one_column(tmp_path, layout):
    spec, by = LAYOUTS[layout]
    out = tmp_path / "study"
    bench.synthetic_study(out, spec)
    s = Study(StudySpec.from_dict(spec))
    s.records = read_journal(out / "runs.jsonl", s.spec)
    fig = s.plot_summary(tmp_path / "s.png", by=by)
    assert fig.get_figwidth() == pytest.approx(3.5)
    assert clipped_text(fig) == [] and overlapping_text(fig) == [] and small_text(fig) == []


def test_by_a_key_draws_one_ecdf_per_value_in_each_case_panel(synthetic, tmp_path, capsys):
    out = _copy(synthetic, tmp_path)
    assert main(["summarize", str(out), "--by", "observer.alpha", "--figure-format", "png,pdf,svg"]) == 0
    assert "summary.pdf, summary.svg" in capsys.readouterr().out
    assert (out / "summary.pdf").read_bytes()[:5] == b"%PDF-" and b"<svg" in (out / "summary.svg").read_bytes()[:400]
    df = pd.read_parquet(out / "runs.parquet")
    spec = StudySpec.from_dict(SMALL)
    fig = figures.plot_summary(df, spec, by="observer.alpha")
    colours = figures._group_colors(3, True)
    t_panels = fig.axes[0:8:2]  # a row per case: t_nu_1pct, then z_final
    for case, ax in zip(spec.cases, t_panels):
        lines = [line for line in ax.get_lines() if len(line.get_xdata()) > 0]
        assert len(lines) == 3, f"case {case}: one ECDF per alpha"
        for line, colour, alpha in zip(lines, colours, (250.0, 500.0, 1000.0)):
            assert matplotlib.colors.to_rgba(line.get_color()) == pytest.approx(colour)
            rows = df[(df["case"] == case) & (df["observer.alpha"] == alpha)]
            reached = rows["t_nu_1pct"].notna().mean()
            assert line.get_ydata()[-1] == pytest.approx(reached), "ends at the share that got there"
    assert [t.get_text() for t in fig.legends[0].get_texts()] == ["250", "500", "1000"]


@pytest.mark.parametrize("by, reason", [("control.kp", "not a varied key of the study"),
                                        ("poses.initial", "a vector of 6; give one component"),
                                        ("poses.initial[6]", "poses.initial[0] to poses.initial[5]"),
                                        ("observer.alpha[0]", "a choice or a grid; give it whole"),
                                        ("poses.initial[x]", "KEY[i]")])
def test_a_by_key_the_study_does_not_vary_is_refused_in_one_line_before_anything_is_written(
        synthetic, tmp_path, capsys, by, reason):
    out = _copy(synthetic, tmp_path)
    before = {p.name: p.stat().st_mtime_ns for p in out.iterdir()}
    assert main(["summarize", str(out), "--by", by]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"--by {by!r}" in err and reason in err, err
    assert {p.name: p.stat().st_mtime_ns for p in out.iterdir()} == before


def test_a_number_drawn_in_a_box_is_grouped_whole_by_its_quartiles():
    spec = StudySpec.from_dict(LAYOUTS["two cases, long key names"][0])
    frame = pd.DataFrame({"scenario": np.repeat(np.arange(8), 2), "case": [1, 2] * 8,
                          "control.max_translation_speed": np.repeat(np.linspace(0.2, 0.6, 8), 2)})
    labels, which, ordered = figures.factor(spec, frame, "control.max_translation_speed")
    assert ordered and labels[0].startswith("Q1 [") and list(which) == list(np.repeat([0, 0, 1, 1, 2, 2, 3, 3], 2))
    with pytest.raises(ConfigError, match="'control.max_translation_speed' is a number; give it whole"):
        figures.factor(spec, frame, "control.max_translation_speed[0]")


def test_an_unknown_figure_format_is_refused(synthetic, tmp_path, capsys):
    out = _copy(synthetic, tmp_path)
    assert main(["summarize", str(out), "--figure-format", "png,jpeg"]) == 2
    assert "--figure-format jpeg" in capsys.readouterr().err


# --- report.html ------------------------------------------------------------------------------------
def test_report_holds_the_outcomes_claims_figure_and_failures_and_opens_in_a_browser(synthetic, tmp_path):
    out = _copy(synthetic, tmp_path)
    assert main(["summarize", str(out), "--claims"]) == 0
    page = check_report(out / "report.html")
    assert page.sections == ["Outcomes", "Paired ratios", "Claims", "Figure", page.sections[4], "Spec"]
    records = read_journal(out / "runs.jsonl", StudySpec.from_dict(SMALL))
    failed = [(i, int(c), m["status"]) for i, r in sorted(records.items()) for c, m in sorted(r["cases"].items())
              if m["status"] != "completed"]
    assert failed, "the synthetic study has diverged runs"
    assert page.sections[4] == f"Failed scenarios ({len({i for i, _, _ in failed})})"
    outcomes, paired, claims, failures = page.tables
    ended = sorted({status for _, _, status in failed})  # a row per other outcome, before completed
    assert [row[0] for row in outcomes] == ["", "runs", *ended, "completed", "converged", "reached 1e-4",
                                            "t_nu_1pct (s)", "t_z_10pct (s)", "nu_final / nu0", "z_final (1/m)"]
    assert [row[0] for row in claims[1:]] == list(CLAIMS)
    assert [(int(r[0]), int(r[1]), r[2]) for r in failures[1:]] == failed
    figure, = page.images
    png = np.asarray(Image.open(out / "summary.png").convert("RGBA"))
    # summary.png's drawing, rendered for a screen: at least SCREEN_PX wide, the same proportions
    assert figure.shape[1] >= SCREEN_PX and png.shape[1] < SCREEN_PX
    assert figure.shape[0] / figure.shape[1] == pytest.approx(png.shape[0] / png.shape[1], abs=2 / png.shape[1])
    dom, screenshot = open_in_browser(out / "report.html", tmp_path)
    assert dom.sections == page.sections and dom.title == page.title
    assert [len(t) for t in dom.tables] == [len(t) for t in page.tables], "the browser read every row"
    assert shows(screenshot, figure), "the browser drew the figure"

