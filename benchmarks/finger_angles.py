"""Where a hand's fingers face each other: the angle between two fingers' pads over its opposition and
flexion, every finger free-closed to the same flexion.

    python benchmarks/finger_angles.py [--hand shadow] [--pair th,ff] [--flex 0.2,0.5,0.8,1.1,1.4] [--name NAME]

The angle between the palmar normals of the two fingers' last links (mogx.models.hand_kinematics, what
the type rules read as "closing towards each other": 120 deg or more, Thresholds.opposed_from_rad), at
5 oppositions across the hand's range. Prints a table; with --name writes benchmarks/results/NAME.json.
"""

import argparse

import numpy as np

from _common import command_line, result_name, save
from mogx.models import hands
from mogx.models.hand_kinematics import finger_angles_rad


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--hand", default="shadow", help=f"one of {', '.join(hands.NAMES)}")
    parser.add_argument("--pair", help="two finger names, comma-separated (default: the first finger the opposition "
                                       "turns and the first it does not)")
    parser.add_argument("--flex", default="0.2,0.5,0.8,1.1,1.4", help="flexions, rad, comma-separated")
    parser.add_argument("--name", type=result_name)
    args = parser.parse_args()
    try:
        hand = hands.hand(args.hand)
        flexions = [float(f) for f in args.flex.split(",")]
    except ValueError as error:
        parser.error(str(error))
    names = [f.name for f in hand.fingers]
    # by default the first finger the opposition turns and the first it does not
    pair = args.pair.split(",") if args.pair else [hand.opposition.fingers[0],
                                                   next(n for n in names if n not in hand.opposition.fingers)]
    if len(pair) != 2 or not set(pair) <= set(names):
        parser.error(f"--pair must be two of {', '.join(names)}, got {args.pair!r}")
    a, b = names.index(pair[0]), names.index(pair[1])
    rows = []
    print(f"| opposition (rad) | " + " | ".join(f"flexion {f:g}" for f in flexions) + " |")
    print("| --- |" + " --- |" * len(flexions))
    for opposition in hand.opposition_samples():
        degrees = []
        for flex in flexions:
            pose = hand.pose(flex, opposition)
            joints = np.array([pose.get(j, 0.0) for j in hand.joints])
            degrees.append(float(np.degrees(finger_angles_rad(hand, joints, opposition)[a, b])))
        rows.append({"opposition_rad": float(opposition), "angle_deg": degrees})
        print(f"| {opposition:.3f} | " + " | ".join(f"{d:.0f}" for d in degrees) + " |")
    if args.name:
        save(args.name, dict(command=command_line("benchmarks/finger_angles.py"), hand=hand.name, pair=pair,
                             flex_rad=flexions, rows=rows))


if __name__ == "__main__":
    main()
