"""The defaults pick from a pile of blocks, not only from round objects (issue 13).

The paper's hand "keeps performing stochastic grasps ... until a total of 100 successful
cases are collected" for every shape, and a success "holds two or more objects in the air".
Until 2026-12-15, 63a3519 mogx's hand, with a quarter of the BarrettHand's published finger force and
a claw nearly closed before it reached the pile, picked two cubes in about 1 grasp of 32.
"""

import numpy as np

from mogx.models.scene import SceneConfig
from mogx.rollout.config import GraspConfig
from mogx.rollout.engine import GraspEngine

BLOCKS = SceneConfig(kind="cuboid", size="large")  # 50 cubes of 32 mm in the default bin
GRASPS = 16


def test_defaults_pick_two_or_more_blocks():
    # two settled piles instead of eight: the same physics and routine, less settling
    rows = GraspEngine(BLOCKS, GraspConfig(n_piles=2), seed=0, backend="native", batch_size=8).run(np.arange(GRASPS))
    assert not rows["diverged"].any() and rows["thrown_count"].sum() == 0
    # 3 of 16 is 19 %; the drive of 2026-12-15, 16a9fc8 and claw (--set finger_stall_nm=0.6 breakaway_nm=0.4
    # preshape_rad=1.2) give 0 of these 16 on today's physics, today's defaults 4, and the 2026-12-15, da21722
    # physics 5 (docs/journal.md, "The finger drive"; benchmarks/README.md, "Physics cost")
    assert rows["success"].sum() >= 3, rows["held_count"]
