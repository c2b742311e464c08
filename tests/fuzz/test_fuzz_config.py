"""Property tests of the configuration and study-spec readers with arbitrary tables (issue 16):
whatever a file or a dict holds, load_config and StudySpec.from_dict return or raise ConfigError,
the message naming where; no other exception, no crash. Run in a subprocess by
tests/python/test_fuzz.py. 2000 examples each (FUZZ_EXAMPLES to change)."""
import os

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from visp_active import ConfigError, StudySpec, load_config
from visp_active.config import KEYS

EXAMPLES = int(os.environ.get("FUZZ_EXAMPLES", "2000"))
FUZZ = settings(max_examples=EXAMPLES, deadline=None, derandomize=True, database=None,
                suppress_health_check=list(HealthCheck))

scalars = st.one_of(st.none(), st.booleans(), st.integers(), st.integers(-2**70, 2**70), st.floats(),
                    st.sampled_from([0.0, -0.0, 5e-324, 1e308, 1e16, 10**400, 2**64, -1, 0.5, 4.0, 500.0]),
                    st.text(max_size=6))
values = st.recursive(scalars, lambda children: st.one_of(st.lists(children, max_size=6),
                                                          st.dictionaries(st.text(max_size=5), children, max_size=3)),
                      max_leaves=12)
keys = st.one_of(st.sampled_from(sorted(KEYS)), st.text(max_size=12))
tables = st.dictionaries(keys, values, max_size=5)


@FUZZ
@given(tables)
def test_load_config_returns_or_refuses(table):
    try:
        load_config(table)
    except ConfigError as err:
        assert str(err).startswith("dict:") or str(err).startswith("--"), str(err)


distributions = st.one_of(values, st.fixed_dictionaries({"low": values, "high": values}),
                          st.fixed_dictionaries({"values": values}), st.fixed_dictionaries({"grid": values}))
specs = st.fixed_dictionaries({}, optional={
    "study": st.dictionaries(st.sampled_from(["scenarios", "seed", "mode", "cases", "series", "series_every",
                                              "early_stop", "max_scenarios", "bogus"]), values, max_size=4),
    "base": st.dictionaries(keys, values, max_size=3),
    "vary": st.dictionaries(keys, distributions, max_size=3),
})


@FUZZ
@given(specs)
def test_study_specs_return_or_refuse(table):
    try:
        StudySpec.from_dict(table)
    except ConfigError:
        pass
