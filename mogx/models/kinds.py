"""The settings each kind and size gets besides the defaults: its bin and its routine, one row a
kind and size, with the measurement that chose it (each on the same grasp ids against the
defaults; docs/journal.md, "Settings per kind and size" and "Bins per kind", gives the tables and
the commands).

Plain data: a bin by its name in mogx.models.scene.BINS (SceneConfig reads it for a scene without
a bin of its own), the routine as named settings (mogx.rollout.settings applies them in
kind_configs). A run records the rows its streams used (run.json's kind_settings and scenes), so
its data replays with them whatever this table says later; a run's --set overrides them.
"""

from typing import NamedTuple

from mogx.models import hands, wrist

NARROW_SPREAD_RAD = (0.0, 0.5)  # F1 and F2 side by side opposite F3: a two-sided scoop
SCOOP = {"spread_range_rad": NARROW_SPREAD_RAD}
# the arm pushes up to the fingertips' rated load (mogx.models.wrist.FIRM_PUSH_N)
SCOOP_AND_PUSH = {**SCOOP, "wrist_push_n": wrist.FIRM_PUSH_N}


class Tuning(NamedTuple):
    settings: dict  # named settings (mogx/rollout/settings.py)
    bin: str | None  # a name in mogx.models.scene.BINS; None: its size's bin
    evidence: str


_POINTED_LARGE = ("0.21-0.33 of a cube's volume, 50 pile half as deep as 50 cubes and the open claw stands on "
                  "their points: closing across the pile as a scoop picks 2.5-3 times as often as the full "
                  "spread range; in the small sizes' bin, where the open claw touches the walls at the end of "
                  "0-9 of some 70 ticks, 12.5-41.7 % of 48 grasps against 2.1-22.9 % in the large bin")
_POINTED_SMALL = ("already in the small sizes' bin: the scoop alone picks the small cones and triangular "
                  "pyramids 3-5 times as often as the full spread range, with an arm that pushes the claw in "
                  "up to the fingertips' rated load 5-8 times (48 grasps each)")
KIND_TUNING: dict[tuple[str, str], Tuning] = {
    ("cone", "small"): Tuning(SCOOP_AND_PUSH, None, _POINTED_SMALL),
    ("cone", "large"): Tuning(SCOOP, "small", _POINTED_LARGE),
    ("square_pyramid", "small"): Tuning(SCOOP_AND_PUSH, None, _POINTED_SMALL),
    ("square_pyramid", "large"): Tuning(SCOOP, "small", _POINTED_LARGE),
    ("triangular_pyramid", "small"): Tuning(SCOOP_AND_PUSH, None, _POINTED_SMALL),
    ("triangular_pyramid", "large"): Tuning(SCOOP, "small", _POINTED_LARGE),
    ("bolt", "real"): Tuning({}, "small", "50 bolts (21 g, an 8 mm shank) spread thin in the large bin: 3.1 % "
                                            "of 96 grasps there, 20.8 % in the small sizes' bin"),
    ("strawberry", "real"): Tuning({}, "small", "25 mm across like the small shapes, and spread as thin in the "
                                                  "large bin: 2.1 % of 48 grasps there, 12.5 % in the small one"),
    ("peanut", "real"): Tuning(SCOOP_AND_PUSH, "bowl", (
        "50 peanuts (1.5 g, 13 mm across) lie one layer deep in the small bin and slip out between the closing "
        "claw's fingers (benchmarks/trace_grasp.py: 9 inside at the closing's start, 0 at its end): 0 of 48 "
        "grasps there with the scoop and push; 30.2 % of 96 in the bowl, where the claw touches its walls at "
        "the end of 25-62 of 69-87 ticks; 10.4 % of 48 in the bowl with the arm's default 20 N push")),
    ("coin", "real"): Tuning(SCOOP_AND_PUSH, "coin_bowl", (
        "50 coins (1.75 mm thick) lie one layer deep in any bin whose floor holds them; in the smooth 25 deg "
        "bowl they heap up: 15.6 % of 96 grasps with the scoop and push; 6.2 % at 18 deg, 5.2 % at 30 deg, and "
        "at MuJoCo's default friction 1.0, which holds them where they fall, 2.1 % at 18 deg and 7.3 % at "
        "25 deg (benchmarks/results/sweep_s12_coin_bowl.json)")),
}


def kind_bin(kind: str, size: str) -> str | None:
    """The name of a kind and size's own bin (mogx.models.scene.BINS), or None for its size's."""
    row = KIND_TUNING.get((kind, size))
    return row.bin if row else None


def kind_settings(kind: str, size: str, hand: str = "barrett", kind_own: bool = True) -> dict:
    """The named settings of a kind and size with a hand: the hand's own (mogx.models.hand.Hand.settings),
    then the kind's: for the BarrettHand its row here, for another hand its own Hand.kind_settings (the
    bins of this table are every hand's). kind_own=False leaves the kind's settings out, the hand's alone:
    the rows a kind's own are chosen against."""
    row = KIND_TUNING.get((kind, size))
    described = hands.hand(hand)
    own = dict(row.settings) if row and hand == "barrett" else described.kind_settings.get((kind, size), {})
    return {**described.settings, **(own if kind_own else {})}
