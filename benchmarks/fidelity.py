"""Physics settings against a reference on the same grasp ids: how much faster, and whether the outcomes differ.

    python benchmarks/fidelity.py --kinds sphere/large,cuboid/large,cuboid/small,torus/large --grasps 256 \\
        --b "timestep_s=0.004" [--b "object_condim=3" ...] [--a "NAME=VALUE ..."] [--chunk 32] [--name fidelity]

A and each B are `python -m mogx.collect --set` settings (space-separated; any GraspConfig or
SceneConfig field, `bin.FIELD`), each on top of the defaults; A is the reference (the
defaults unless given). All run grasp ids 0..n-1 of seed 0 on native, in alternating
chunks (A, then each B), so that the machine's drift hits all alike and A's outcomes are
computed once for every B; each setting's grasps/s is its grasps over the seconds of its
own chunks. Per kind and B it prints both outcome tables and the p-values against A of:
  - the success rate: a two-proportion z-test (pooled, two-sided);
  - the held-count distribution (0, 1, 2, 3, 4 or more): a chi-square test of homogeneity;
  - the primary type of the successes (`mogx.analysis.types`): a chi-square test of homogeneity;
  - divergence: Fisher's exact test, one-sided (B diverges more than A).
Chi-square columns with fewer than 5 grasps in both settings together go into one
"other" column, so that no expected count is tiny. A p-value under 0.05 marks a
difference at the 5 % level. Writes benchmarks/results/NAME.json with the command line.
"""

import argparse
import time

import numpy as np
from scipy import stats

from _common import command_line, positive_int, result_name, save
from mogx.analysis.types import label_all, primary_type
from mogx.rollout.engine import GraspEngine
from mogx.rollout.settings import kind_configs, parse_settings
from sweep import kinds_arg

HELD_BINS = 5  # held 0..3, then 4 or more
ALPHA = 0.05
MIN_COLUMN = 5  # chi-square columns with fewer grasps than this (both settings together) are pooled


def two_proportion_p(successes_a: int, successes_b: int, n: int) -> float:
    """Two-sided p-value of a pooled two-proportion z-test, n trials each."""
    pooled = (successes_a + successes_b) / (2 * n)
    if pooled in (0.0, 1.0):
        return 1.0  # both all-fail or all-succeed: no difference to see
    z = (successes_a - successes_b) / n / np.sqrt(pooled * (1 - pooled) * 2 / n)
    return float(2 * stats.norm.sf(abs(z)))


def homogeneity_p(counts_a: dict, counts_b: dict) -> float:
    """Chi-square test that two count tables (category -> count) come from one distribution."""
    names = sorted(set(counts_a) | set(counts_b), key=str)
    table = np.array([[counts_a.get(c, 0) for c in names], [counts_b.get(c, 0) for c in names]], float)
    sparse = table.sum(0) < MIN_COLUMN
    table = np.column_stack([table[:, ~sparse], table[:, sparse].sum(1)]) if sparse.any() else table
    table = table[:, table.sum(0) > 0]
    if table.shape[1] < 2 or (table.sum(1) == 0).any():
        return 1.0  # one category only, or one side empty: nothing to compare
    return float(stats.chi2_contingency(table)[1])


def outcome_table(rows: dict) -> dict:
    held = np.minimum(rows["held_count"], HELD_BINS - 1)
    success = rows["success"].astype(bool)
    records = {name: values[success] for name, values in rows.items()}
    types = [primary_type(c) for c in label_all(records)] if success.any() else []
    return dict(successes=int(success.sum()), held_hist=np.bincount(held, minlength=HELD_BINS).tolist(),
                diverged=int(rows["diverged"].sum()), thrown_out=int(rows["thrown_count"].sum()),
                primary_types={name: types.count(name) for name in sorted(set(types))})


def p_values(a: dict, b: dict, grasps: int) -> dict:
    """The four tests of B's outcome tables against A's."""
    held = lambda t: dict(enumerate(t["held_hist"]))
    return dict(
        success=two_proportion_p(a["successes"], b["successes"], grasps),
        held_count=homogeneity_p(held(a), held(b)),
        primary_type=homogeneity_p(a["primary_types"], b["primary_types"]),
        diverged=float(stats.fisher_exact([[b["diverged"], grasps - b["diverged"]],
                                           [a["diverged"], grasps - a["diverged"]]], alternative="greater")[1]))


def compare(kind: str, size: str, settings_a: dict, settings_bs: list, grasps: int, chunk: int) -> list[dict]:
    """Runs A and every B on ids 0..grasps-1 in alternating chunks (A, B1, B2, ... per chunk):
    per B, the timings, both outcome tables and the p-values against A."""
    engines = []
    for settings in [settings_a] + settings_bs:
        grasp, scene = kind_configs(kind, size, settings)
        engines.append(GraspEngine(scene, grasp, seed=0, backend="native", batch_size=chunk))
    seconds, parts = [0.0] * len(engines), [[] for _ in engines]
    for start in range(0, grasps, chunk):
        ids = np.arange(start, min(start + chunk, grasps))
        for i, engine in enumerate(engines):
            begin = time.perf_counter()
            parts[i].append(engine.run(ids))
            seconds[i] += time.perf_counter() - begin
    tables = []
    for engine, chunks in zip(engines, parts):
        rows = {name: np.concatenate([c[name] for c in chunks]) for name in chunks[0]}
        tables.append(outcome_table(rows))
    a = tables[0]
    results = []
    for settings_b, b, seconds_b in zip(settings_bs, tables[1:], seconds[1:]):
        p = p_values(a, b, grasps)
        results.append(dict(kind=kind, size=size, b_settings=settings_b, grasps=grasps,
                            grasps_per_s_a=grasps / seconds[0], grasps_per_s_b=grasps / seconds_b,
                            speed_ratio=seconds[0] / seconds_b, a=a, b=b, p_values=p,
                            equivalent=bool(min(p.values()) >= ALPHA)))
    return results


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--kinds", type=kinds_arg, default=[("sphere", "large")], help="KIND/SIZE,...")
    parser.add_argument("--grasps", type=positive_int, default=256)
    parser.add_argument("--a", default="", metavar="'NAME=VALUE ...'", help="the reference (default: the defaults)")
    parser.add_argument("--b", action="append", required=True, metavar="'NAME=VALUE ...'",
                        help="a setting measured against A; give it again for more, all run side by side")
    parser.add_argument("--chunk", type=positive_int, default=32, help="grasps a setting runs before the other's turn")
    parser.add_argument("--name", type=result_name, default="fidelity", help="results file: benchmarks/results/NAME.json")
    args = parser.parse_args()
    try:
        settings_a, settings_bs = parse_settings(args.a.split()), [parse_settings(b.split()) for b in args.b]
        for kind, size in args.kinds:  # every config is valid before anything runs
            for settings in [settings_a] + settings_bs:
                kind_configs(kind, size, settings)
    except ValueError as error:
        parser.error(str(error))
    print(f"A: {args.a or 'the defaults'}    B: {' | '.join(args.b)}    {args.grasps} grasps a kind and setting")
    print("| kind | size | B | grasps/s A / B | ratio | success A / B | held 0/1/2/3/4+ A ; B | diverged A / B "
          "| thrown A / B | p success | p held | p type |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    results = []
    for kind, size in args.kinds:
        for r, text_b in zip(compare(kind, size, settings_a, settings_bs, args.grasps, args.chunk), args.b):
            results.append(r)
            a, b, p = r["a"], r["b"], r["p_values"]
            print(f"| {kind} | {size} | `{text_b}` | {r['grasps_per_s_a']:.2f} / {r['grasps_per_s_b']:.2f} | "
                  f"{r['speed_ratio']:.2f} | {a['successes'] / args.grasps:.1%} / {b['successes'] / args.grasps:.1%} | "
                  f"{'/'.join(map(str, a['held_hist']))} ; {'/'.join(map(str, b['held_hist']))} | "
                  f"{a['diverged']} / {b['diverged']} | {a['thrown_out']} / {b['thrown_out']} | {p['success']:.3f} | "
                  f"{p['held_count']:.3f} | {p['primary_type']:.3f} |", flush=True)
            print(f"    primary types A {a['primary_types']}\n    primary types B {b['primary_types']}")
        save(args.name, dict(command=command_line("benchmarks/fidelity.py"), a=settings_a,
                             b=settings_bs, grasps=args.grasps, rows=results), show=False)
    for text_b, settings_b in zip(args.b, settings_bs):
        mine = [r for r in results if r["b_settings"] == settings_b]
        print(f"B `{text_b}`: speed ratio B/A median {np.median([r['speed_ratio'] for r in mine]):.2f} over "
              f"{len(mine)} kinds; {'no' if all(r['equivalent'] for r in mine) else 'a'} significant difference "
              f"at the 5 % level")


if __name__ == "__main__":
    main()
