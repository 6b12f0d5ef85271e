"""The measured distributions behind the type rules' thresholds (docs/types.md shows the figure).

    python -m mogx.analysis.distributions runs/demo --out docs/img/type_thresholds.png

Over the successful grasps of a data set, each read after the hold: the normal force on each touched hand
part of each held object (press_n), the object-object forces, the angle from the palm's plane of the
distal links of the fingers that touch the objects (large flexion from upward_from_rad), the held objects'
mean depth below the palm's face (funnel_depth_m), the spread (adducted_below_rad, fully_abducted_from_rad)
and how far each motor ran ahead of its link (resistance_lag_rad). Each panel marks its threshold. Prints
the numbers the docs quote.
"""

import argparse
import sys

import numpy as np

from mogx import dataset as mogx_dataset
from mogx.analysis.features import grasp_records, part_touch, view
from mogx.analysis.types import LIFTED_JOINTS, Thresholds, hand_thresholds, object_depth_m
from mogx.models import hands


def measure(records: dict, hand=hands.DEFAULT) -> dict:
    """Flat arrays of the measured values."""
    h = view(hand)
    held = records["held_mask"]
    touch = part_touch(records["contact_parts"]) & held[..., None]
    joints = records[LIFTED_JOINTS]
    touching_finger = np.stack([touch[..., np.r_[links, tip, side]].any((1, 2)) for links, tip, side in h.parts], 1)
    depth = object_depth_m(held, records["held_pose_palm"], h.hand.palm_face_m)
    out = dict(spread_rad=h.spread_rad(joints), distal_link_rad=h.distal_link_rad(joints)[touching_finger],
               depth_m=np.nanmean(depth, axis=1), lag_rad=h.lag_rad(records["finger_target_final"], joints).ravel())
    if "hand_force_n" in records:
        out["part_force_n"] = records["hand_force_n"][touch]
        pairs = np.triu(records["held_contacts"], 1)
        out["object_force_n"] = records["object_force_n"][pairs]
    return out


def plot(values: dict, t: Thresholds, path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 5, figsize=(20, 3.4))
    ax = axes[0]
    if "part_force_n" in values:
        bins = np.logspace(-3, 2, 51)
        ax.hist(np.maximum(values["part_force_n"], 1e-3), bins, alpha=0.7, label="object on a hand part")
        ax.hist(np.maximum(values["object_force_n"], 1e-3), bins, alpha=0.7, label="object on object")
        ax.set_xscale("log")
        ax.axvline(t.press_n, color="k", ls="--", label=f"press_n {t.press_n} N")
        ax.legend(fontsize=7)
    ax.set(xlabel="normal force of a contact (N; 0 drawn at 1e-3)", ylabel="contacts")
    ax = axes[1]
    ax.hist(np.rad2deg(values["distal_link_rad"]), np.linspace(90, 240, 51))
    ax.axvline(np.rad2deg(t.upward_from_rad), color="k", ls="--", label="upward_from_rad (large flexion)")
    ax.set(xlabel="touching finger: distal link from the palm's plane (deg)", ylabel="fingers")
    ax.legend(fontsize=7)
    ax = axes[2]
    ax.hist(values["depth_m"] * 1000, np.linspace(0, 120, 49))
    ax.axvline(t.funnel_depth_m * 1000, color="k", ls="--", label="funnel_depth_m")
    ax.set(xlabel="held objects' mean depth below the palm (mm)", ylabel="grasps")
    ax.legend(fontsize=7)
    ax = axes[3]
    ax.hist(np.rad2deg(values["spread_rad"]), np.linspace(0, 180, 37))
    for x, name in ((t.adducted_below_rad, "adducted below"), (t.fully_abducted_from_rad, "fully abducted from")):
        ax.axvline(np.rad2deg(x), color="k", ls="--")
    ax.set(xlabel="spread after the hold (deg)", ylabel="grasps")
    ax = axes[4]
    ax.hist(np.rad2deg(values["lag_rad"]), np.linspace(-10, 60, 36))
    ax.axvline(np.rad2deg(t.resistance_lag_rad), color="k", ls="--", label="resistance_lag_rad")
    ax.set(xlabel="motor target minus proximal angle (deg)", ylabel="fingers")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m mogx.analysis.distributions", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("dir", help="a data set directory written by mogx.collect")
    p.add_argument("--out", required=True, help="the PNG to write")
    args = p.parse_args(argv)
    try:
        ds = mogx_dataset.open(args.dir)
    except (FileNotFoundError, ValueError) as error:
        p.error(str(error))
    rows = np.flatnonzero(ds["success"] & ~ds["diverged"])
    if not len(rows):
        p.error(f"{ds.path} holds no successful grasps")
    values = measure(grasp_records(ds, rows), ds.hand)
    t = hand_thresholds(ds.hand)
    plot(values, t, args.out)
    print(f"{len(rows)} successes of {len(ds)} attempts")
    if "part_force_n" in values:
        f = values["part_force_n"]
        print(f"part contacts: {len(f)}, quartiles {np.percentile(f, [25, 50, 75]).round(3)} N, "
              f"above press_n {np.mean(f > t.press_n):.0%}, in [0.2, 1] N {np.mean((f > 0.2) & (f < 1)):.0%}")
        o = values["object_force_n"]
        print(f"object pairs: {len(o)}, above press_n {np.mean(o > t.press_n):.0%}")
    distal = np.rad2deg(values["distal_link_rad"])
    print(f"touching fingers: {len(distal)}, distal link quartiles {np.percentile(distal, [25, 50, 75]).round(0)} deg, "
          f"bent upward {np.mean(distal >= np.rad2deg(t.upward_from_rad)):.0%}")
    depth = values["depth_m"] * 1000
    print(f"mean depth quartiles {np.percentile(depth, [25, 50, 75]).round(0)} mm, "
          f"within funnel_depth_m {np.mean(depth < t.funnel_depth_m * 1000):.0%}")
    print(f"spread quartiles {np.rad2deg(np.percentile(values['spread_rad'], [25, 50, 75])).round(0)} deg")
    return 0


if __name__ == "__main__":
    sys.exit(main())
