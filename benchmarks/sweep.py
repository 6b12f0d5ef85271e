"""Sweep settings on the same grasp ids: success and held counts per kind and size, side by side.

    python benchmarks/sweep.py --kinds cuboid/large,sphere/small --grasps 32 \\
        [--set n_objects=40 ...] --variant "size_m=0.04" --variant "size_m=0.04 n_objects=30" [--name NAME]

The first row of each kind is the base: the defaults with every --set applied. Each
--variant adds its space-separated settings (`python -m mogx.collect --set`'s names:
any GraspConfig or SceneConfig field, `bin.FIELD`) to the base. Every row runs grasp
ids 0..n-1 of seed 0 on native, so rows differ only by their settings. Prints a
markdown table and writes benchmarks/results/NAME.json with the command line.
`--hand-only` leaves out the kinds' own settings (mogx/models/kinds.py, Hand.kind_settings; a kind's own
bin stays): the rows a kind's own settings are chosen from.
`--types` also labels each row's successes by the paper's grasp types (mogx.analysis.types,
the rules `python -m mogx.analyze` reports) and prints each type's share of them.
"""

import argparse
import time

import numpy as np

from _common import command_line, positive_int, result_name, save
from mogx.analysis.types import TYPES, label_all
from mogx.dataset import held_histogram
from mogx.models import hands
from mogx.models.objects import check_size
from mogx.rollout.engine import GraspEngine
from mogx.rollout.settings import kind_configs, parse_settings



def kinds_arg(text: str) -> list[tuple[str, str]]:
    """argparse type: comma-separated KIND/SIZE pairs, each a known kind in one of its sizes."""
    pairs = []
    for item in text.split(","):
        kind, slash, size = item.partition("/")
        if not slash:
            raise argparse.ArgumentTypeError(f"{item!r} is not KIND/SIZE (for example cuboid/large)")
        try:
            check_size(kind, size)
        except ValueError as error:
            raise argparse.ArgumentTypeError(str(error)) from None
        pairs.append((kind, size))
    return pairs


def type_counts(rows: dict, hand: str = "barrett") -> dict:
    """How many of the successes each grasp type labels (a grasp of a combination counts for each)."""
    success = {name: column[rows["success"]] for name, column in rows.items()}
    counts = (label_all(success, hand=hand) > 0).sum(0)
    return {name: int(c) for name, c in zip(TYPES, counts)}


def run_row(kind: str, size: str, settings: dict, grasps: int, batch: int, types: bool = False,
            hand: str = "barrett", kind_own: bool = True) -> dict:
    grasp, scene = kind_configs(kind, size, settings, hand=hand, kind_own=kind_own)
    engine = GraspEngine(scene, grasp, seed=0, backend="native", batch_size=batch)
    start = time.perf_counter()
    rows = engine.run(np.arange(grasps))
    seconds = time.perf_counter() - start
    row = dict(success_rate=float(rows["success"].mean()), successes=int(rows["success"].sum()),
               held_hist=held_histogram(rows["held_count"]), max_held=int(rows["held_count"].max()),
               diverged=int(rows["diverged"].sum()), thrown_out=int(rows["thrown_count"].sum()),
               grasps_per_s=grasps / seconds)
    return {**row, "types": type_counts(rows, hand)} if types else row


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--hand", default=hands.DEFAULT, help=f"one of {', '.join(hands.NAMES)} (mogx.models.hands)")
    parser.add_argument("--kinds", type=kinds_arg, default=[("cuboid", "large")], help="KIND/SIZE,...")
    parser.add_argument("--grasps", type=positive_int, default=32)
    parser.add_argument("--batch", type=positive_int, default=32)
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE", help="applies to every row")
    parser.add_argument("--variant", action="append", default=[], metavar="'NAME=VALUE ...'",
                        help="a row: these settings on top of the base (repeatable)")
    parser.add_argument("--no-base", action="store_true", help="run the variants only")
    parser.add_argument("--hand-only", action="store_true",
                        help="rows without the kinds' own settings (mogx.models.kinds, Hand.kind_settings): the "
                             "hand's own and the row's, as a kind's own are chosen")
    parser.add_argument("--types", action="store_true", help="label the successes by grasp type too")
    parser.add_argument("--name", type=result_name, default="sweep", help="results file: benchmarks/results/NAME.json")
    args = parser.parse_args()
    try:
        base = parse_settings(args.set)
        variants = [] if args.no_base else [("base", {})]
        variants += [(text, parse_settings(text.split())) for text in args.variant]
        for kind, size in args.kinds:  # every row's configs are valid before anything runs
            for _, settings in variants:
                kind_configs(kind, size, {**base, **settings}, hand=args.hand, kind_own=not args.hand_only)
    except ValueError as error:
        parser.error(str(error))
    if not variants:
        parser.error("nothing to run: --no-base needs at least one --variant")
    results = []
    print("| kind | size | variant | success | held 0/1/2/3/4/5/6+ | diverged | thrown | grasps/s |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for kind, size in args.kinds:
        for label, settings in variants:
            row = run_row(kind, size, {**base, **settings}, args.grasps, args.batch, args.types, args.hand,
                          kind_own=not args.hand_only)
            results.append(dict(kind=kind, size=size, variant=label, settings={**base, **settings}, **row))
            hist = "/".join(map(str, row["held_hist"]))
            print(f"| {kind} | {size} | {label} | {row['success_rate']:.1%} | {hist} | {row['diverged']} | "
                  f"{row['thrown_out']} | {row['grasps_per_s']:.2f} |", flush=True)
            if args.types:
                print("|  |  |  | types: " + ", ".join(f"{t} {c}" for t, c in row["types"].items() if c) + " |")
            save(args.name, dict(command=command_line("benchmarks/sweep.py"), hand=args.hand, grasps=args.grasps,
                                 kind_own=not args.hand_only, base=base, rows=results), show=False)


if __name__ == "__main__":
    main()
