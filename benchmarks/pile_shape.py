"""Where a settled pile lies in each named bin: how many objects stand near the centre, under the hand,
and how high.

    python benchmarks/pile_shape.py --kinds cone/small,triangular_pyramid/small --bins small,funnel,tray
                                    [--piles 2] [--n-objects 50] [--name pile_shape]

For each kind and size and each bin of mogx.models.scene.BINS, settles --piles piles (piles 0, 1, ...,
as a stream's grasps draw them) and gives, as the mean over them: the objects whose centres lie within
4 cm and 6 cm of the bin's centre (the middle of what a closing hand spans), the highest centre within
6 cm, and the highest centre anywhere (m above the bin's floor). Writes benchmarks/results/NAME.json.
"""

import argparse

import numpy as np

from _common import command_line, positive_int, result_name, save
from mogx.models.scene import BINS, SceneConfig, compile_scene, object_qpos_slice, settled_piles

NEAR_M = (0.04, 0.06)


def pile_shape(config: SceneConfig, piles: int) -> dict:
    model = compile_scene(config)
    qpos = settled_piles(model, config, list(range(piles)))[:, object_qpos_slice(model)]
    xyz = qpos.reshape(piles, config.n_objects, 7)[..., :3]
    radius, height = np.hypot(xyz[..., 0], xyz[..., 1]), xyz[..., 2]
    near = radius < NEAR_M[1]
    return {"within_4cm": float((radius < NEAR_M[0]).sum(1).mean()), "within_6cm": float(near.sum(1).mean()),
            "top_within_6cm_m": float(np.where(near, height, 0.0).max(1).mean()),
            "top_m": float(height.max(1).mean())}


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--kinds", required=True, help="comma-separated KIND/SIZE")
    parser.add_argument("--bins", default=",".join(BINS), help=f"comma-separated, of {', '.join(BINS)}")
    parser.add_argument("--piles", type=positive_int, default=2)
    parser.add_argument("--n-objects", type=positive_int, default=SceneConfig.n_objects)
    parser.add_argument("--name", type=result_name, default="pile_shape")
    args = parser.parse_args()
    bins = args.bins.split(",")
    for name in bins:
        if name not in BINS:
            parser.error(f"unknown bin {name!r}; valid: {', '.join(BINS)}")
    rows = []
    print("| kind | size | bin | within 4 cm | within 6 cm | top within 6 cm (m) | top (m) |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for kind_size in args.kinds.split(","):
        kind, _, size = kind_size.partition("/")
        for name in bins:
            try:
                config = SceneConfig(kind, size, n_objects=args.n_objects, bin=BINS[name])
            except ValueError as error:
                parser.error(str(error))
            row = {"kind": kind, "size": size, "bin": name, **pile_shape(config, args.piles)}
            rows.append(row)
            print(f"| {kind} | {size} | {name} | {row['within_4cm']:.1f} | {row['within_6cm']:.1f} | "
                  f"{row['top_within_6cm_m']:.3f} | {row['top_m']:.3f} |", flush=True)
    save(args.name, dict(command=command_line("benchmarks/pile_shape.py"), piles=args.piles,
                         n_objects=args.n_objects, rows=rows))


if __name__ == "__main__":
    main()
