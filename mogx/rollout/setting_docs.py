"""The reference row of every setting `--set NAME=VALUE` reaches: its unit, meaning and source.
Name, type and default come from the config classes themselves (mogx/rollout/settings.py);
docs/settings.md is this table, printed by `python -m mogx.rollout.setting_docs`, and a test checks
that every settable name has its row and that the page is the table.
"""

import argparse
import sys
import typing

# name: (unit, meaning, source of the default)
SETTING_DOCS = {
    # GraspConfig: the routine
    "timestep_s": ("s", "physics step of the scene and the grasp",
                   "mogx: 4 ms gives the 2 ms step's outcomes (benchmarks/README.md, physics cost)"),
    "control_tick_s": ("s", "control tick: the policy acts once a tick (a whole number of steps)",
                       "mogx: 10 steps of 4 ms"),
    "x_range_m": ("m", "wrist position over the bin centre, x, drawn uniformly (a, a fixes it)",
                  "mogx: the paper's approach over the bin, 3 cm either way"),
    "y_range_m": ("m", "the same, y", "as x_range_m"),
    "yaw_range_rad": ("rad", "wrist yaw, drawn uniformly", "any yaw"),
    "spread_range_rad": ("rad", "finger spread, drawn uniformly", "the BarrettHand's spread range, 0-180 deg [BH-MAN]"),
    "preshape_rad": ("rad", "finger flexion while approaching: an open claw",
                     "mogx: measured best for blocks entering the claw (docs/journal.md)"),
    "depth_range_m": ("m", "how far below the pile's top the palm is aimed, drawn uniformly (the wrist force "
                      "bounds the push)", "mogx: measured (docs/journal.md)"),
    "descend_speed_m_s": ("m/s", "wrist speed on the way down", "mogx: the same outcomes as 0.15 in fewer steps"),
    "close_lead_ticks": ("ticks", "the closing starts this many ticks before the wrist reaches its goal",
                         "mogx: 0, closing on arrival as the paper's routine"),
    "wiggle_m": ("m", "radius of a circle the wrist target stirs through while descending and closing",
                 "mogx: 0, no stir"),
    "wiggle_period_s": ("s", "one turn of that circle", "mogx"),
    "p_flex": ("", "per tick, the probability that a finger's target flexes by step_deg", "the paper, p = 0.7"),
    "q_extend": ("", "per tick, the probability that it extends by step_deg (p_flex + q_extend <= 1)",
                 "the paper, q = 0.1"),
    "step_deg": ("deg", "a walk step", "the paper, 3 deg"),
    "stop": ("", "distribution of the closing's length: uniform or geometric", "mogx: uniform covers the flexion "
             "range evenly from loose to closed"),
    "stop_ticks": ("ticks", "closing ticks: uniform in [a, b], or a + Geom(1 / (b - a)) capped at b",
                   "mogx: measured (docs/journal.md)"),
    "lift_height_m": ("m", "palm above the bin's rim at the end of the lift", "mogx"),
    "lift_speed_m_s": ("m/s", "wrist speed on the way up", "mogx: the same outcomes as 0.3 in fewer steps"),
    "hold_s": ("s", "hold still after the lift, before the grasp is evaluated", "mogx"),
    "held_margin_m": ("m", "a held object's centre stands at least this far above the rim", "mogx"),
    "held_radius_m": ("m", "and at most this far from the palm", "mogx"),
    "early_end": ("", "end a grasp once nothing can be held any more (no held count changes)",
                  "mogx: tested against early_end=false"),
    "n_piles": ("", "settled piles a stream's grasps start from (each drawn per grasp)", "mogx"),
    # SceneConfig: the scene
    "n_objects": ("", "objects in the bin", "the brief's 30-50; 50 holds more in the hand (measured)"),
    "size_m": ("m", "a basic shape's characteristic length instead of its size's (none: the size's)",
               "the paper's two sizes (mogx/models/objects.py)"),
    "object_friction": ("", "the objects' sliding friction (none: the kind's own)", "docs/models.md"),
    "object_solref_s": ("s", "the objects' contact time constant, larger is softer (none: the kind's own)",
                        "docs/models.md"),
    "hand_friction": ("", "sliding friction of the hand's links", "MuJoCo's default"),
    "wrist_push_n": ("N", "the most the arm pushes down into a pile, beyond the hand's weight",
                     "mogx: a guarded move's threshold, under a UR5e's 150 N protective stop; measured"),
    "finger_stall_nm": ("N m", "a finger motor's stall torque, proximal-equivalent",
                        "the BarrettHand's 2 kg active load at the fingertip [BH-WIKI]"),
    "breakaway_nm": ("N m", "the TorqueSwitch's breakaway: the most the proximal link pushes",
                     "1/3 N m below the stall: the distal strain gauge's 2 kg at 5 cm [BH-WIKI]"),
    "hand_solref_s": ("s", "contact time constant of the hand's links", "MuJoCo's default"),
    "object_condim": ("", "contact dimensionality of the objects: 1, 3, 4 or 6 (none: the kind's own)",
                      "mogx: 3 drops the pile's torsional and rolling friction, the same outcomes (physics cost)"),
    "hand_condim": ("", "contact dimensionality of the hand's links (none: MuJoCo's default 3)", "MuJoCo"),
    "bin_condim": ("", "contact dimensionality of the bin (none: the kind's own)", "MuJoCo's default"),
    "solver": ("", "MuJoCo's constraint solver: newton, cg or pgs (pgs on native only)", "MuJoCo's default"),
    "cone": ("", "friction cone: pyramidal or elliptic", "MuJoCo's default"),
    "solver_iterations": ("", "the solver's iteration cap", "mogx: MJX needs the room (measured)"),
    "ls_iterations": ("", "the line search's iteration cap", "mogx: fewer drift MJX by mm (measured)"),
    "tolerance": ("", "the solver's tolerance", "MuJoCo's default"),
    "sleep_tolerance": ("m/s", "MuJoCo's sleeping islands: a still tree under this speed sleeps (none: nothing "
                        "sleeps; MJX always runs awake)", "mogx: the same outcomes (physics cost)"),
    # BinConfig: the bin, on top of the kind's or size's own
    "bin.inner_m": ("m", "inner side of the square bin", "mogx: the open claw clears its walls"),
    "bin.wall_height_m": ("m", "height of its walls", "mogx"),
    "bin.wall_thickness_m": ("m", "thickness of its walls", "mogx"),
    "bin.flat_m": ("m", "side of the floor's flat centre", "mogx"),
    "bin.slope_deg": ("deg", "incline of the floor from the flat centre up to the walls: a pile, not a layer",
                      "mogx"),
    "bin.friction": ("", "sliding friction of the bin's floor and walls", "MuJoCo's default; 0.2 for a smooth "
                     "plastic bin (GraspIt!'s plastic on metal)"),
}


def _default(name: str):
    from mogx.models.scene import BinConfig, SceneConfig
    from mogx.rollout.config import GraspConfig
    from mogx.rollout.settings import _fields, _where

    cls, field = _where(name)
    return _fields(cls)[field].default, {GraspConfig: "GraspConfig", SceneConfig: "SceneConfig",
                                        BinConfig: "BinConfig"}[cls]


def reference_table() -> str:
    """docs/settings.md's table: every setting with its class, type, default, unit, meaning and source."""
    from mogx.rollout.settings import _expected, _fields, _where, setting_names

    lines = ["| setting | of | value | default | unit | meaning | source |", "| --- | --- | --- | --- | --- | --- | --- |"]
    for name in setting_names():
        unit, meaning, source = SETTING_DOCS[name]
        cls, field = _where(name)
        default, owner = _default(name)
        shown = "none" if default is None else ",".join(f"{v:g}" for v in default) if isinstance(default, tuple) \
            else str(default).lower() if isinstance(default, bool) else f"{default:g}" if isinstance(default, float) \
            else str(default)
        spec = _fields(cls)[field]
        value = "a word" if str in (typing.get_args(spec.type) or (spec.type,)) else _expected(spec)
        lines.append(f"| `{name}` | {owner} | {value} | {shown} | {unit} | {meaning} | {source} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    argparse.ArgumentParser(prog="python -m mogx.rollout.setting_docs",
                            description="Prints docs/settings.md's table: every setting --set reaches, with its "
                                        "class, value, default, unit, meaning and source.").parse_args(argv)
    sys.stdout.write(reference_table())
    return 0


if __name__ == "__main__":
    sys.exit(main())
