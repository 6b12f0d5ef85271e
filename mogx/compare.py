"""`python -m mogx.compare DIR [DIR ...]`: the paper's taxonomy across hands, one table.

    python -m mogx.compare runs/paper runs/paper_shadow --out compare       # compare/compare.md, .json, examples

For each data set (one hand each; its `hand` attribute says which): its successes labelled by the
rules (docs/types.md), the 12 types and the paper's 16 combinations (its Table "Multiple and
hybrid types") as counts and shares of the successes, beside the paper's Human and Barrett columns
with their N/A cells, a rendered typical example per type and hand (--render), and the held-count
distribution of each hand by kind and size.
"""

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from mogx import analyze
from mogx.analysis import cluster as clustering
from mogx.analysis.features import feature_matrix, grasp_records
from mogx.analysis.types import PAPER_BARRETT_NA, PAPER_NAMES, TYPES, hand_thresholds
from mogx.errors import UsageError

# The paper's Table "Multiple and hybrid types": 16 combinations, all shown on the human hand; N/A on the
# Barrett under multiple finger-finger clips, multiple tripods, and cup, tracks, inverse basket and max
# with scissors. "Multiple lateral pinches" are multiple fingertip-finger pinches, a tip on a finger's side.
PAPER_COMBINATIONS = (
    ("Multiple scissors", ("abduction_clip", "abduction_clip"), True),
    ("Multiple finger-palm clips", ("finger_palm_clip", "finger_palm_clip"), True),
    ("Multiple finger-finger clips", ("finger_finger_clip", "finger_finger_clip"), False),
    ("Multiple fingertip-fingertip pinches", ("fingertip_fingertip_pinch", "fingertip_fingertip_pinch"), True),
    ("Multiple lateral pinches", ("fingertip_finger_pinch", "fingertip_finger_pinch"), True),
    ("Multiple tripods", ("multi_finger_pinch", "multi_finger_pinch"), False),
    ("Cylindrical & fingertip-fingertip pinch", ("cylindrical", "fingertip_fingertip_pinch"), True),
    ("Cylindrical & scissors", ("cylindrical", "abduction_clip"), True),
    ("Funnel & scissors", ("funnel", "abduction_clip"), True),
    ("Funnel & fingertip-fingertip pinch", ("funnel", "fingertip_fingertip_pinch"), True),
    ("Cup & scissors", ("cup", "abduction_clip"), False),
    ("Cup & finger-palm clip", ("cup", "finger_palm_clip"), True),
    ("Tracks & scissors", ("tracks", "abduction_clip"), False),
    ("Tracks & finger-palm clip", ("tracks", "finger_palm_clip"), True),
    ("Inverse basket & scissors", ("inverse_basket", "abduction_clip"), False),
    ("Max & scissors", ("max", "abduction_clip"), False),
)


def shows(counts: np.ndarray, types: tuple) -> np.ndarray:
    """(N,) which grasps (type counts, N x 12) show a combination: both types, or a type twice."""
    a, b = TYPES.index(types[0]), TYPES.index(types[1])
    return counts[:, a] >= 2 if a == b else (counts[:, a] >= 1) & (counts[:, b] >= 1)


def hand_column(data_dir, out: Path, render: int) -> dict:
    """One data set's column: its hand, type and combination counts, examples and held counts by kind."""
    with analyze.open_dataset(data_dir) as ds:
        rows = np.flatnonzero(ds["success"])
        hand = ds.hand
        records = grasp_records(ds, rows)
        labels = analyze.label(records, hand) if len(rows) else None
        counts = labels.counts if labels else np.zeros((0, len(TYPES)), np.int64)
        streams, attempts, successes, hist = analyze.stream_table(ds)
        examples, combination_examples, clusters = {}, {}, None
        t = hand_thresholds(hand)
        features = feature_matrix(records, hand, t.press_n, t.opposed_from_rad)
        x = clustering.standardise(features)
        if len(rows) >= clustering.MIN_GRASPS:
            result = clustering.cluster(features, "kmeans", None, 0)
            clusters = dict(k=result.k, silhouette=float(max(result.k_scores.values())),
                            **analyze.cluster_findings(result, labels))
        if render and len(rows) >= 2:
            from mogx.analysis.render import Replayer
            from mogx.models.render import save_png

            replayer = Replayer(ds.config)

            def draw(i: int, file: str) -> dict:
                image, _ = replayer.render(records["object"][i], records["size"][i], records["grasp_id"][i],
                                           records["held_mask"][i])
                save_png(image, out / file)
                return dict(file=file, grasp_id=int(records["grasp_id"][i]))

            for name, i in analyze.example_rows(labels, x, hand.part_names, records.get("hand_force_n")).items():
                examples[name] = draw(i, f"example_{hand.name}_{name}.png")
            # the combinations the paper's Barrett lacks, where this hand forms them: its most typical grasp of each
            for name, types, barrett in PAPER_COMBINATIONS:
                shown = np.flatnonzero(shows(counts, types))
                if not barrett and len(shown):
                    slug = "_".join(name.lower().replace("&", "").split())
                    combination_examples[name] = draw(int(clustering.typical(x, shown, 1)[0]),
                                                      f"example_{hand.name}_{slug}.png")
            for u in clusters["uncovered"] if clusters else []:  # each candidate type's most typical grasp
                i = int(clustering.typical(x, np.flatnonzero(result.labels == u["cluster"]), 1)[0])
                u["file"] = draw(i, f"cluster_{hand.name}_{u['cluster']}.png")["file"]
    n = max(len(rows), 1)
    return dict(
        dataset=str(Path(data_dir)), hand=hand.name, title=hand.title, successes=int(len(rows)),
        attempts=int(attempts.sum()),
        types={t: dict(grasps=int((counts[:, j] > 0).sum()), share=float((counts[:, j] > 0).sum() / n))
               for j, t in enumerate(TYPES)},
        unlabelled=dict(grasps=int((~counts.any(1)).sum()), share=float((~counts.any(1)).sum() / n)),
        combinations={name: dict(grasps=int(shows(counts, types).sum()), share=float(shows(counts, types).sum() / n))
                      for name, types, _ in PAPER_COMBINATIONS},
        examples=examples, combination_examples=combination_examples, clusters=clusters,
        by_kind=[dict(stream=s, attempts=int(a), successes=int(k), held_hist=h.tolist())
                 for s, a, k, h in zip(streams, attempts, successes, hist)])


def _cell(entry: dict, example: dict | None = None) -> str:
    text = f"{entry['grasps']} ({entry['share']:.1%})" if entry["grasps"] else "0"
    return text + (f" [example]({example['file']})" if example else "")


def page(columns: list[dict]) -> str:
    """The comparison as markdown."""
    heads = " | ".join(f"{c['title']} ({c['successes']} successes)" for c in columns)
    lines = ["# The taxonomy across hands", "",
             "Types by the rules (docs/types.md): grasps showing each, and their share of the hand's successes; "
             "the paper's Human and Barrett columns from its Table \"Grasp types\" (Y: shown, N/A: not).", "",
             f"| type | Human (paper) | Barrett (paper) | {heads} |", "| --- | --- | --- | " + "--- | " * len(columns)]
    for t in TYPES:
        cells = " | ".join(_cell(c["types"][t], c["examples"].get(t)) for c in columns)
        lines.append(f"| {PAPER_NAMES[t]} | Y | {'N/A' if t in PAPER_BARRETT_NA else 'Y'} | {cells} |")
    lines.append("| unlabelled (no type fits) | | | " + " | ".join(_cell(c["unlabelled"]) for c in columns) + " |")
    lines += ["", "The paper's 16 combinations (Table \"Multiple and hybrid types\"): grasps showing both types, "
              "or a type twice.", "",
              f"| combination | Human (paper) | Barrett (paper) | {heads} |",
              "| --- | --- | --- | " + "--- | " * len(columns)]
    for name, _, barrett in PAPER_COMBINATIONS:
        cells = " | ".join(_cell(c["combinations"][name], c["combination_examples"].get(name)) for c in columns)
        lines.append(f"| {name} | Y | {'Y' if barrett else 'N/A'} | {cells} |")
    lines += ["", "Candidate types by clustering (k-means on the standardised features, k by silhouette): "
              "agreement with the rules' primary types (adjusted Rand index) and the clusters of 5 % or more of "
              "the successes that no rule type covers (most of their grasps unlabelled).", "",
              "| hand | k | silhouette | ARI with the rules | uncovered clusters (share, unlabelled) |",
              "| --- | --- | --- | --- | --- |"]
    for c in columns:
        k = c["clusters"]
        if k:
            uncovered = ", ".join(f"{u['cluster']} ({u['share']:.0%}, {u['unlabelled_share']:.0%})"
                                  + (f" [example]({u['file']})" if "file" in u else "")
                                  for u in k["uncovered"]) or "none"
            lines.append(f"| {c['title']} | {k['k']} | {k['silhouette']:.2f} | {k['rules_ari']:.2f} | {uncovered} |")
    for c in columns:
        lines += ["", f"## {c['title']}: held counts by kind and size ({c['dataset']})", "",
                  "| kind and size | attempts | successes | rate | held 0/1/2/3/4/5/6+ |", "| --- | --- | --- | --- | --- |"]
        for s in c["by_kind"]:
            rate = s["successes"] / max(s["attempts"], 1)
            lines.append(f"| {s['stream']} | {s['attempts']} | {s['successes']} | {rate:.1%} | "
                         f"{'/'.join(map(str, s['held_hist']))} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m mogx.compare", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("dirs", nargs="+", help="data set directories written by mogx.collect, one hand each")
    p.add_argument("--out", default="compare", help="output directory (default compare)")
    p.add_argument("--render", type=int, default=1, help="1: a rendered typical example per type and hand; 0: none")
    args = p.parse_args(argv)
    try:
        if args.render not in (0, 1):
            raise UsageError(f"--render must be 0 or 1, got {args.render}")
        for d in args.dirs:
            analyze.open_dataset(d).close()  # every data set opens before any work
        if args.render:
            from mogx.analysis.render import rendering_problem

            problem = rendering_problem()
            if problem:
                raise UsageError(problem)
    except (UsageError, ValueError) as error:
        p.error(str(error))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    columns = [hand_column(d, out, args.render) for d in args.dirs]
    (out / "compare.json").write_text(json.dumps(columns, indent=1))
    text = page(columns)
    (out / "compare.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
