"""The benchmark scripts' own arithmetic: the fidelity tests' p-values against textbook values."""

import argparse
import shlex
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent.parent / "benchmarks"))

import fidelity  # noqa: E402
from _common import command_line, result_name  # noqa: E402


def test_two_proportion_p_matches_the_textbook():
    # 50 of 100 against 65 of 100: pooled 0.575, z = -0.15 / sqrt(0.575 * 0.425 * 0.02) = -2.144, p = 0.032
    assert fidelity.two_proportion_p(50, 65, 100) == pytest.approx(0.0320, abs=5e-4)
    assert fidelity.two_proportion_p(30, 30, 256) == pytest.approx(1.0)
    assert fidelity.two_proportion_p(0, 0, 256) == 1.0


def test_homogeneity_p_pools_sparse_columns_and_sees_a_shift():
    same = {0: 40, 1: 30, 2: 20, 3: 10}
    assert fidelity.homogeneity_p(same, same) == pytest.approx(1.0)
    # a 2 x 2 table [[30, 70], [50, 50]], expected [[40, 60], [40, 60]]; with Yates' correction (scipy's
    # default at 1 dof) chi-square = (|30 - 40| - 0.5)^2 * (1/40 + 1/60 + 1/40 + 1/60) = 7.52, p = 0.0061
    assert fidelity.homogeneity_p({"a": 30, "b": 70}, {"a": 50, "b": 50}) == pytest.approx(0.0061, abs=5e-4)
    # columns under 5 grasps in both together are pooled into one "other" column (1 against 2 here)
    assert fidelity.homogeneity_p({0: 40, 1: 30, 5: 1}, {0: 40, 1: 30, 6: 2}) > 0.5
    # a shift of grasps from held 1-3 to held 0 is seen
    assert fidelity.homogeneity_p({0: 70, 1: 10, 2: 10, 3: 10}, {0: 50, 1: 1, 2: 1, 3: 1}) < 0.05
    assert fidelity.homogeneity_p({"cup": 3}, {"cup": 5}) == 1.0  # one category: nothing to compare


def test_result_names_stay_inside_the_results_folder():
    assert result_name("sweep_s7") == "sweep_s7"
    for bad in ("/tmp/x", "../x", "a/b", "", ".hidden"):
        with pytest.raises(argparse.ArgumentTypeError, match="plain file name"):
            result_name(bad)


def test_a_recorded_command_runs_again_as_given(monkeypatch):
    # a --variant holds several settings in one argument: joined with plain spaces it would split in two
    argv = ["sweep.py", "--variant", "depth_range_m=0.08,0.12 wrist_push_n=40", "--name", "x"]
    monkeypatch.setattr(sys, "argv", argv)
    assert shlex.split(command_line("benchmarks/sweep.py")) == ["python", "benchmarks/sweep.py"] + argv[1:]
