"""Figures: what a decimated line keeps, and that drawing to a file never touches pyplot."""
import subprocess
import sys

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from visp_active.plots import decimated


@settings(max_examples=200, deadline=None)
@given(n=st.integers(1, 20000), columns=st.integers(1, 1200), seed=st.integers(0, 2**32 - 1))
def test_a_decimated_line_keeps_its_ends_its_extremes_and_its_envelope(n, columns, seed):
    t = np.arange(n) * 1e-3
    y = np.random.default_rng(seed).standard_normal(n).cumsum()
    td, yd = decimated(t, y, columns)
    assert td[0] == t[0] and yd[0] == y[0] and td[-1] == t[-1] and yd[-1] == y[-1]
    assert np.all(np.diff(td) > 0), "time order, no sample twice"
    assert yd.max() == y.max() and yd.min() == y.min()
    kept = np.searchsorted(t, td)
    np.testing.assert_array_equal(y[kept], yd)  # samples of the series, not interpolations
    assert len(td) <= max(n, 2 * columns + 2 * (n // columns) + 2)
    # Envelope: every run of n // columns samples has its extremes among the kept ones.
    run = n // columns
    if run >= 4:
        for start in range(1, n - run, run):
            block = slice(start, start + run)
            inside = (kept >= start) & (kept < start + run)
            assert yd[inside].max() == y[block].max() and yd[inside].min() == y[block].min()


def test_saving_fig1_imports_neither_pyplot_nor_pandas(tmp_path):
    # A figure written to a file is drawn by Agg alone; pyplot (and its backend choice) and pandas,
    # which pyarrow pulls in through pa.array(ndarray), are not needed for paper's outputs.
    code = (
        "import sys\n"
        "from visp_active import PaperExperiment, Scenario\n"
        "sc = Scenario(); sc.duration = 0.05\n"
        "e = PaperExperiment(scenario=sc); e.run(); e.save(sys.argv[1])\n"
        "print(sorted(m for m in ('matplotlib.pyplot', 'pandas') if m in sys.modules))\n"
    )
    out = subprocess.run([sys.executable, "-c", code, str(tmp_path / "p")], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout + out.stderr
    assert (tmp_path / "p" / "fig1.png").read_bytes()[:4] == b"\x89PNG"
