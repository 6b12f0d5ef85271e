"""The same rows for the same seed as the tree the digests were recorded on (tests/golden.py):
a tiny collection through `python -m mogx.collect`, and a kind with settings and a bin of its own."""

import numpy as np

import golden
from mogx.rollout.engine import GraspEngine
from mogx.rollout.settings import kind_configs
from test_collect import _rows


def test_collected_rows_are_the_recorded_ones(reference):
    golden.check("collect_tiny_native", _rows(reference))


def test_a_tuned_kind_gives_the_recorded_rows():
    """Large cones: their own spread (a scoop) and the small sizes' bin, both from the kind tables."""
    grasp, scene = kind_configs("cone", "large", {"n_objects": 10, "stop_ticks": (5, 12), "hold_s": 0.12,
                                                  "n_piles": 2, "lift_height_m": 0.06})
    rows = GraspEngine(scene, grasp, seed=4, backend="native", batch_size=3).run(np.arange(5))
    golden.check("cone_large_native", rows)


# run.json's digest of each preset, as recorded before the run specs were resolved in one place: a run
# directory of then resumes now (a change of mogx's defaults changes these, and refuses to resume)
PRESET_DIGESTS = {"paper": "1b95df12c5afecfe", "everyday": "08a814fdad915ae7", "demo": "09035c18f3642f1f"}


def test_preset_runs_keep_their_recorded_digests():
    from mogx.collect.command import _parser, _run_config

    for preset, digest in PRESET_DIGESTS.items():
        assert _run_config(_parser().parse_args(["--preset", preset])).digest == digest, preset
