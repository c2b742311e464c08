"""visp-active compare (issue 18, point 5): two studies over the same draws, matched scenario by scenario."""
import json
import shutil

import numpy as np
import pandas as pd
import pytest

from figure_check import clipped_text, overlapping_text, small_text
from report_check import check_report, open_in_browser, shows
from visp_active import Comparison, ConfigError, Study, StudySpec
from visp_active import _io
from visp_active.analysis.report import SCREEN_PX
from visp_active.cli import main

BOX = {"low": [-0.05, -0.05, 0.55, -20, -20, -45], "high": [0.05, 0.05, 0.8, 20, 20, 45]}
CASES = [1, 2]  # case 1 uses active.orbit_speed (the setting changed), case 2 does not: its pairs are all equal


def _spec(orbit=0.8, **study):
    """2 draws crossed with a grid of 2 (4 scenarios), 2.5 s each: a second of running in all."""
    return {"study": {"scenarios": 2, "seed": 5, "cases": CASES, **study},
            "base": {"simulation.duration": 2.5, "active.orbit_speed": orbit},
            "vary": {"poses.initial": BOX, "observer.chi_hat0": {"grid": [0.8, 1.5]}}}


@pytest.fixture(scope="module")
def studies(tmp_path_factory):
    """Study A (active.orbit_speed 0.8) and study B (0.6) over the same draws, run once for the module."""
    root = tmp_path_factory.mktemp("compare")
    a = Study.from_spec(_spec(0.8)).run(out=root / "a", workers=1)
    b = Study.from_spec(_spec(0.6)).run(out=root / "b", workers=1)
    return root, a, b


@pytest.fixture(scope="module")
def compared(studies):
    """`visp-active compare a b --out c --by observer.chi_hat0`, run once."""
    root, _, _ = studies
    status = main(["compare", str(root / "a"), str(root / "b"), "--out", str(root / "c"), "--by", "observer.chi_hat0"])
    assert status == 0
    return root / "c"


def _records(folder):
    return {r["scenario"]: r for r in map(json.loads, (folder / "runs.jsonl").read_text().splitlines())}


def test_a_scenarios_pair_is_the_ratio_of_its_two_records(studies, compared):
    root, _, _ = studies
    table = pd.read_parquet(compared / "compare.parquet")
    ra, rb = _records(root / "a"), _records(root / "b")
    assert len(table) == 4 * len(CASES) and sorted(set(table["scenario"])) == [0, 1, 2, 3]
    checked = 0
    for row in table.to_dict("records"):
        a, b = ra[row["scenario"]], rb[row["scenario"]]
        ma, mb = a["cases"][str(row["case"])], b["cases"][str(row["case"])]
        assert a["parameters"]["poses.initial"] == b["parameters"]["poses.initial"], "the same draw"
        assert row["observer.chi_hat0"] == a["parameters"]["observer.chi_hat0"] == b["parameters"]["observer.chi_hat0"]
        assert row["poses.initial[2]"] == a["parameters"]["poses.initial"][2]
        for m in ("z_final", "t_z_10pct", "v_max"):
            if ma[m] and mb[m] is not None:  # the table's ratio is exactly the records' (no rounding between)
                assert row[f"{m}_ratio"] == mb[m] / ma[m] and row[f"{m}_diff"] == mb[m] - ma[m]
                assert row[f"{m}_a"] == ma[m] and row[f"{m}_b"] == mb[m]
                checked += 1
    assert checked >= 4 * len(CASES), "the pairs checked must include every row of one metric"
    case2 = table[table["case"] == 2]
    assert (case2["z_final_ratio"] == 1.0).all(), "case 2 does not use active.orbit_speed: B equals A"
    assert (table[table["case"] == 1]["z_final_ratio"] != 1.0).any(), "case 1 does: the setting changed something"


def test_compare_json_summarises_the_table(studies, compared):
    root, a, b = studies
    doc = json.loads((compared / "compare.json").read_text())
    table = pd.read_parquet(compared / "compare.parquet")
    assert doc["a"]["spec_hash"] == a.spec.hash() and doc["b"]["spec_hash"] == b.spec.hash()
    assert doc["differences"] == {"active.orbit_speed": {"a": 0.8, "b": 0.6}}
    assert doc["matched"] == 4 and doc["scenarios"] == 4 and doc["cases"] == CASES and doc["by"] == "observer.chi_hat0"
    for case in CASES:
        g = table[table["case"] == case]
        m = doc["per_case"][str(case)]["metrics"]["z_final"]
        assert m["ratio"]["median"] == pytest.approx(float(np.median(g["z_final_ratio"])), rel=1e-12)
        assert m["b_lower"] == int((g["z_final_diff"] < 0).sum())
        assert m["b_higher"] == int((g["z_final_diff"] > 0).sum())
        assert m["b_lower"] + m["b_higher"] + m["equal"] == m["pairs"] == 4
        low, high = m["ratio"]["median_ci"]
        assert low <= m["ratio"]["median"] <= high
        converged = doc["per_case"][str(case)]["converged"]
        assert converged["a"] == pytest.approx(g["converged_a"].mean())
        assert converged["a_only"] == int((g["converged_a"] & ~g["converged_b"]).sum())
        assert converged["a_only"] + converged["b_only"] + converged["both"] + converged["neither"] == 4
        t = doc["per_case"][str(case)]["metrics"]["t_nu_1pct"]
        assert t["never_reached"]["a"] == int((~g["t_nu_1pct_reached_a"]).sum())
        assert (g.loc[~g["t_nu_1pct_reached_a"], "t_nu_1pct_a"] == 2.5).all(), "never reached: the duration"
    # case 2 is unchanged: no pair differs, the sign test has nothing to test
    assert doc["per_case"]["2"]["metrics"]["z_final"]["sign_test_p"] is None


def test_the_outputs_are_reproducible_and_published_whole(studies, compared, tmp_path):
    root, _, _ = studies
    again = tmp_path / "again"
    assert main(["compare", str(root / "a"), str(root / "b"), "--out", str(again), "--by", "observer.chi_hat0"]) == 0
    assert (again / "compare.json").read_text() == (compared / "compare.json").read_text(), "seeded bootstrap"
    assert _io.folder_kind(compared) == "compare"
    assert sorted(p.name for p in compared.iterdir()) == sorted([".visp-active", "compare.json", "compare.parquet",
                                                                 "compare.png", "report.html"])


def test_study_compare_from_python_is_the_command(studies, compared):
    root, a, b = studies
    comparison = a.compare(b)
    pd.testing.assert_frame_equal(comparison.table, pd.read_parquet(compared / "compare.parquet"))
    folders = Comparison.from_folders(root / "a", root / "b")
    pd.testing.assert_frame_equal(folders.table, comparison.table)
    doc = json.loads((compared / "compare.json").read_text())
    assert {k: v for k, v in folders.summary.items() if k not in ("a", "b")} == \
        {k: v for k, v in doc.items() if k not in ("a", "b", "by")}
    labels, which = comparison.groups("poses.initial[2]")  # quartiles of a box's component
    assert labels[0].startswith("Q1 [") and set(which) <= set(range(len(labels)))
    z = comparison.table["poses.initial[2]"].to_numpy()
    assert all(z[which == j].max() <= z[which == j + 1].min() for j in range(len(labels) - 1)), "ordered by value"


def test_a_partial_side_is_matched_on_the_scenarios_done_in_both(studies, tmp_path, capsys):
    root, _, _ = studies
    partial = tmp_path / "b-partial"
    shutil.copytree(root / "b", partial)
    lines = (partial / "runs.jsonl").read_text().splitlines(keepends=True)
    kept = [line for line in lines if json.loads(line)["scenario"] in (1, 3)]
    (partial / "runs.jsonl").write_text("".join(kept))
    assert main(["compare", str(root / "a"), str(partial), "--out", str(tmp_path / "c")]) == 0
    assert "2 of 4 scenarios matched (done: A 4, B 2)" in capsys.readouterr().out
    doc = json.loads((tmp_path / "c" / "compare.json").read_text())
    assert doc["matched"] == 2 and doc["a"]["done"] == 4 and doc["b"]["done"] == 2
    assert sorted(set(pd.read_parquet(tmp_path / "c" / "compare.parquet")["scenario"])) == [1, 3]
    assert "2 of 4 scenarios done in both" in (tmp_path / "c" / "report.html").read_text()


def test_the_cases_the_setting_does_not_touch_are_one_line(studies, tmp_path, capsys):
    """active.orbit_speed is read by case 1 alone (the active law): case 2 is B = A in every pair,
    folded into one line in the console and the report; case 1 keeps its rows."""
    root, _, _ = studies
    assert main(["compare", str(root / "a"), str(root / "b"), "--out", str(tmp_path / "c")]) == 0
    out = capsys.readouterr().out.splitlines()
    folded = [line for line in out if "B = A in every pair" in line]
    assert folded == ["case 2 observer: B = A in every pair (4 pairs), every metric and the convergence"], out
    assert [line.split()[0] for line in out[2:] if line[:1].isdigit()] == ["1"] * 4, "case 1's rows alone (4 metrics)"
    page = check_report(tmp_path / "c" / "report.html")
    paired = page.tables[3]
    assert {row[0] for row in paired[1:]} == {"1 active"}
    assert folded[0] in (tmp_path / "c" / "report.html").read_text()


def test_the_cases_of_both_are_compared(studies):
    _, a, _ = studies
    b = Study.from_spec(_spec(0.6, cases=[1])).run(workers=1)  # in memory, case 1 alone
    comparison = a.compare(b)
    assert comparison.cases == [1] and list(comparison.summary["per_case"]) == ["1"]
    assert set(comparison.table["case"]) == {1} and len(comparison.table) == 4


def _study_folder(path, spec: dict):
    """A study folder as batch makes it before any scenario is done: study.json and the marker."""
    spec = StudySpec.from_dict(spec)
    path.mkdir()
    (path / "study.json").write_text(json.dumps({"hash": spec.hash(), "spec": spec.canonical()}))
    (path / _io.MARKER).write_text(json.dumps({"kind": "study"}))
    return path


@pytest.mark.parametrize("other, message", [
    (_spec(0.6, seed=6), "not the same scenario draws: study.seed is 5 in"),
    (_spec(0.6, scenarios=3), "not the same scenario draws: study.scenarios is 2 in"),
    (_spec(0.6, mode="image"), "not the same scenario draws: study.mode is 'geometric' in"),
    ({**_spec(0.6), "vary": {"poses.initial": BOX, "observer.chi_hat0": {"grid": [0.8, 1.6]}}},
     "[vary] 'observer.chi_hat0' is {'grid': [0.8, 1.5]} in"),
    ({**_spec(0.6), "vary": {"poses.initial": BOX, "observer.chi_hat0": {"grid": [0.8, 1.5]},
                             "observer.alpha": {"values": [300.0, 500.0]}}},
     "[vary] 'observer.alpha' is 'not varied' in"),
    (_spec(0.8, series=[0]), "the same settings"),  # the series kept do not change a run
    ({**_spec(0.6), "base": {"active.orbit_speed": 0.8, "simulation.duration": 2.5, "observer.d": 1.0}},
     "the same settings"),  # observer.d = 1.0 is data/paper.toml's value: not a change
    (_spec(0.6, cases=[3]), "no case in common"),
    (_spec(0.6), "no scenario is done in both (4 and 0 of 4 done)"),
])
def test_studies_that_cannot_be_paired_are_refused_in_one_line(studies, tmp_path, capsys, other, message):
    root, _, _ = studies
    b = _study_folder(tmp_path / "b", other)
    out = tmp_path / "out"
    assert main(["compare", str(root / "a"), str(b), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and message in err and f"{root / 'a'} and {b}" in err, err
    assert not out.exists(), "nothing written"


@pytest.mark.parametrize("args, message", [
    (["{a}", "{a}"], "the same settings"),
    (["{a}", "{root}"], "no study.json: not a batch folder"),
    (["{a}", "{root}/missing"], "not a folder"),
    (["{a}", "{b}", "--by", "control.kp"], "--by 'control.kp': not a varied key"),
    (["{a}", "{b}", "--by", "poses.initial"], "a vector of 6; give one component, poses.initial[0] to poses.initial[5]"),
    (["{a}", "{b}", "--out", "{a}"], "is DIR_A"),  # an output folder apart from the inputs (_io.check_apart)
    (["{a}", "{b}", "--out", "{a}/inside"], "inside DIR_A"),
])
def test_bad_arguments_are_refused_in_one_line(studies, tmp_path, capsys, args, message):
    root, _, _ = studies
    args = [x.format(a=root / "a", b=root / "b", root=root) for x in args]
    if "--out" not in args:
        args += ["--out", str(tmp_path / "out")]
    assert main(["compare", *args]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and message in err, err
    assert not (tmp_path / "out").exists()


def test_a_users_file_in_the_output_folder_is_kept(studies, compared, tmp_path, capsys):
    root, _, _ = studies
    out = tmp_path / "c"
    shutil.copytree(compared, out)
    (out / "notes.txt").write_text("mine")
    assert main(["compare", str(root / "a"), str(root / "b"), "--out", str(out)]) == 2
    assert "notes.txt, which visp-active did not write" in capsys.readouterr().err
    assert (out / "notes.txt").read_text() == "mine"


def test_the_clipped_text_check_finds_a_title_cut_at_the_edge():
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(3, 2), layout="constrained")  # the ticks inside: only the title can be cut
    FigureCanvasAgg(fig)
    fig.subplots().set_title("a title far too long for a figure three inches wide (hatched)")
    assert clipped_text(fig) == ["a title far too long for a figure three inches wide (hatched)"]


@pytest.mark.parametrize("by", [None, "observer.chi_hat0", "poses.initial[2]"])
def test_the_figure_has_no_clipped_text(studies, tmp_path, by):
    _, a, b = studies
    fig = a.compare(b).plot(tmp_path / "compare.png", by=by)
    assert (tmp_path / "compare.png").read_bytes().startswith(b"\x89PNG")
    assert clipped_text(fig) == [] and overlapping_text(fig) == []
    assert small_text(fig) == [], "readable at one column's width"
    axes = fig.axes
    assert len(axes) == 2 * len(CASES)  # t_nu_1pct and z_final, per case
    case1_z = axes[1]
    assert case1_z.get_xscale() == "log" and case1_z.lines, "the ratios of case 1 drawn on a log axis"
    if by == "observer.chi_hat0":
        assert [t.get_text() for t in fig.legends[0].get_texts()] == ["0.8: 2", "1.5: 2"]
    row = 2 * CASES.index(2)
    texts = [t.get_text() for ax in axes[row:row + 2] for t in ax.texts]
    assert texts == ["B = A in all 4"] * 2, "case 2 does not use active.orbit_speed: said on its panels"


def test_the_report_is_well_formed_and_self_contained_and_opens_in_a_browser(compared, tmp_path):
    page = check_report(compared / "report.html")
    assert len(page.tables) >= 3  # the studies, the settings that differ, converged, the paired metrics
    dom, screenshot = open_in_browser(compared / "report.html", tmp_path)
    assert dom.sections == page.sections and [len(t) for t in dom.tables] == [len(t) for t in page.tables]
    assert shows(screenshot, page.images[0]), "the browser drew the figure"
    assert page.images[0].shape[1] >= SCREEN_PX, "rendered for a screen (compare.png stays one column wide)"
    text = (compared / "report.html").read_text()
    assert "active.orbit_speed" in text and "median B / A [95 %]" in text
