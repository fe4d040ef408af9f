"""A bounded, seeded fuzz of `istallion validate` (issue 13, "Files"): hypothesis
mutates the shipped missions, robot configs, fields and instructions with the
mutations of benchmarks/fuzz_files.py (`make fuzz` runs the long one). Every
case must end with exit 0, 1 or 2 and one-line `FILE:LINE:COL: message` errors:
never an internal error, a traceback or a hang."""
import os
import sys

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(__file__)), "benchmarks"))
import fuzz_files  # noqa: E402

CASES = 300
OP = st.tuples(st.sampled_from(fuzz_files.OPS), st.floats(0, 1), st.integers(1, 64),
               st.one_of(st.sampled_from(fuzz_files.TOKENS), st.binary(min_size=1, max_size=4),
                         st.text(min_size=1, max_size=6)))


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    return str(tmp_path_factory.mktemp("fuzz"))


@settings(max_examples=CASES, derandomize=True, database=None, deadline=None,
          suppress_health_check=list(HealthCheck))
@given(source=st.sampled_from(fuzz_files.SOURCES), ops=st.lists(OP, min_size=1, max_size=4))
def test_mutated_shipped_files_end_in_one_line_and_exit_0_1_or_2(folder, source, ops):
    with open(source, "rb") as fh:
        data = fuzz_files.apply(fh.read(), ops)
    r = fuzz_files.run_case(data, os.path.basename(source), folder, timeout_s=5.0)
    assert r["outcome"] in fuzz_files.GOOD, (r["outcome"], r["code"], r["err"])


def test_the_fuzz_harness_catches_what_it_should(folder):
    """The checks above can fail: a hang and a multi-line message are failures."""
    assert fuzz_files._outcome(3, "istallion: internal error: KeyError") == "internal"
    assert fuzz_files._outcome(2, "a.yaml:1:1: x\n  more") == "not one line"
    assert fuzz_files._outcome(2, "Traceback (most recent call last):") == "traceback"
    assert fuzz_files._outcome(2, "a.yaml:3:4: bad") == "refused"
    with open(fuzz_files.SOURCES[0], "rb") as fh:
        shipped = fh.read()
    assert fuzz_files.run_case(shipped, "m.yaml", folder)["outcome"] == "ok"
    assert fuzz_files.apply(b"a: 1\n", [("insert", 0.0, 1, "!!int ")]) == b"!!int a: 1\n"
