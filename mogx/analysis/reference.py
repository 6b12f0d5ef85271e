"""The reference set: successes labelled by eye from their pictures, against the rules' labels.

    python -m mogx.analysis.reference sample runs/paper25_s9 --n 60 --command "..." --out new.json
    python -m mogx.analysis.reference sheets tests/data/reference_labels.json --out sheets/
    python -m mogx.analysis.reference agree tests/data/reference_labels.json [more.json ...]

The JSON file names, for each data set it draws from, the command that collects it (its source: the
grasps are replayed from it, the data set itself is not kept) and, per grasp, the label given by eye
(the paper's type names joined by " & ", "multiple T" as in mogx.analyze), the split ("tune": used to
set the thresholds, "held_out": only to measure agreement) and a note of what the pictures show; and,
optionally, a second labeller's independent label and note (second_label, second_note).
`sample` draws the grasps of a new set from a data set's successes, spread evenly over its kinds and
sizes, and writes them with empty labels (it never overwrites a file: labels are not to be lost);
`--exclude` leaves out the grasps of sets already labelled, `--split` puts every drawn grasp in one
split (a fresh held-out set);
`sheets` draws the pictures the labels are given from (two grasps a sheet, three views each, the
grasp id only: no rule's label); `agree` prints exact agreement per split and the confusions, and where
three labellers labelled a set, the same against their consensus and over the grasps they all label
alike, and the agreement corrected for chance (Fleiss' and Cohen's kappa).
"""

import argparse
import dataclasses
import json
import sys
from collections import Counter
from pathlib import Path

import numpy as np
from sklearn.metrics import cohen_kappa_score

from mogx import dataset as mogx_dataset
from mogx.analysis.features import grasp_records
from mogx.analysis.types import TYPES, UNLABELLED, Thresholds, hand_thresholds, label_all, label_name

SPLITS = ("tune", "held_out")
VIEW_PX = (420, 380)  # each view of a sheet, width x height in pixels (sheets --view-px sets others)


def load(*paths) -> dict:
    """One reference set from one or more files (their data sets and grasps joined)."""
    reference = dict(datasets={}, grasps=[])
    for path in paths:
        part = json.loads(Path(path).read_text())
        for name, source in part["datasets"].items():
            if reference["datasets"].setdefault(name, source)["dir"] != source["dir"]:
                raise ValueError(f"{path}: data set {name!r} names another dir than an earlier file's")
        reference["grasps"] += part["grasps"]
    keys = Counter(key(g) for g in reference["grasps"])
    if max(keys.values(), default=1) > 1:
        raise ValueError(f"grasps labelled twice (data set, grasp id): {sorted(k for k, c in keys.items() if c > 1)}")
    for g in reference["grasps"]:
        if g["split"] not in SPLITS:
            raise ValueError(f"grasp {g['grasp_id']}: split {g['split']!r}; valid: {', '.join(SPLITS)}")
        labels = [g[k] for k in ("label", "second_label") if g.get(k)] + [x["label"] for x in g.get("guided_labels", [])]
        for t in set().union(*(_types(label) for label in labels)):
            if t not in TYPES and t != UNLABELLED:
                raise ValueError(f"grasp {g['grasp_id']}: unknown type {t!r}; valid: {', '.join(TYPES)}")
    return reference


def _types(label: str) -> set:
    return {t.removeprefix("multiple ") for t in label.split(" & ")}


def key(g: dict) -> tuple[str, int]:
    """A labelled grasp's key: its data set and grasp id (an id is one grasp only within one data set's settings)."""
    return g["dataset"], int(g["grasp_id"])


def rule_labels(reference: dict, root: Path, changes: dict | None = None) -> dict:
    """(data set, grasp id) -> the rules' label, from each source data set (paths relative to root), with
    its hand's thresholds (hand_thresholds) and `changes` (threshold name: value) on top."""
    out = {}
    for name, source in reference["datasets"].items():
        ds = mogx_dataset.open(root / source["dir"])
        ids = [g["grasp_id"] for g in reference["grasps"] if g["dataset"] == name]
        rows = np.flatnonzero(np.isin(ds["grasp_id"], ids))
        records = grasp_records(ds, rows)
        counts = label_all(records, hand_thresholds(ds.hand, **(changes or {})), ds.hand)
        out.update({(name, int(i)): label_name(c) for i, c in zip(records["grasp_id"], counts)})
        ds.close()
    return out


def consensus(g: dict) -> str | None:
    """The label that at least two of a grasp's three labellers gave (the first and the two guided), or None
    (fewer than three labels, or three different ones)."""
    labels = [g["label"]] + [x["label"] for x in g.get("guided_labels", [])]
    label, count = Counter(labels).most_common(1)[0]
    return label if len(labels) >= 3 and count >= 2 else None


def _compare(pairs) -> tuple[int, Counter]:
    """Exact agreements over (eye, rule) label pairs, and the confusions (eye's type -> rules' type or 'none')."""
    same, confusions = 0, Counter()
    for eye, rule in pairs:
        same += eye == rule
        if eye != rule:
            missed, extra = _types(eye) - _types(rule), _types(rule) - _types(eye)
            for t in missed or {"(count)"}:
                for u in extra or {"none"}:
                    confusions[f"{t} -> {u}"] += 1
    return same, confusions


def fleiss_kappa(labels: list[list[str]]) -> float:
    """Fleiss' kappa (Fleiss 1971) of labels given by the same number of raters to each subject: the
    agreement among them beyond what their label frequencies give by chance (1: always the same, 0: chance)."""
    categories = sorted({label for subject in labels for label in subject})
    counts = np.array([[subject.count(c) for c in categories] for subject in labels], float)  # subjects x categories
    raters = counts.sum(1) if len(labels) else np.zeros(1)
    if not (raters == raters[0]).all() or raters[0] < 2:
        raise ValueError("Fleiss' kappa needs at least two labels of every subject, as many for each")
    n = raters[0]
    observed = ((counts * (counts - 1)).sum(1) / (n * (n - 1))).mean()
    chance = ((counts.sum(0) / counts.sum()) ** 2).sum()
    return 1.0 if chance == 1 else float((observed - chance) / (1 - chance))


def _kappas(labels: list[list[str]], rule: list[str]) -> dict:
    """Chance-corrected agreement: Fleiss' kappa among the labellers, Cohen's kappa of each labeller pair and
    of the rules with each labeller (labellers 0: the first, 1-2: the guided)."""
    by = list(zip(*labels))
    # identical labels are full agreement; scikit-learn returns NaN for them when both give one label only
    kappa = lambda a, b: 1.0 if list(a) == list(b) else float(cohen_kappa_score(a, b))
    return dict(labellers_fleiss=fleiss_kappa(labels),
                labellers_cohen={f"{a}-{b}": kappa(by[a], by[b]) for a, b in ((0, 1), (0, 2), (1, 2))},
                rules_cohen={str(a): kappa(rule, by[a]) for a in range(len(by))})


def agreement(reference: dict, rules: dict) -> dict:
    """Per split: grasps, exact agreements with the first labeller, and the confusions; where the set has a
    second labeller's labels, how often the two agree; where it has two guided labellers' labels, the same
    against the three labellers' consensus and over the grasps all three label alike (unanimous), how often
    each pair of the three labellers agrees, and the same chance-corrected (kappa)."""
    result = {}
    for split in SPLITS:
        grasps = [g for g in reference["grasps"] if g["split"] == split]
        same, confusions = _compare((g["label"], rules[key(g)]) for g in grasps)
        result[split] = dict(grasps=len(grasps), agree=same, share=same / max(len(grasps), 1),
                             confusions=dict(confusions.most_common()))
        second = [g for g in grasps if g.get("second_label")]
        if second:
            result[split]["labellers_agree"] = sum(g["label"] == g["second_label"] for g in second)
            result[split]["second_agrees_with_rules"] = sum(g["second_label"] == rules[key(g)] for g in second)
        guided = [g for g in grasps if len(g.get("guided_labels", [])) == 2]
        if guided:
            agreed = [(label, g) for g in guided if (label := consensus(g))]
            same, confusions = _compare((label, rules[key(g)]) for label, g in agreed)
            labels = [[g["label"]] + [x["label"] for x in g["guided_labels"]] for g in guided]
            unanimous = [(ls[0], g) for ls, g in zip(labels, guided) if len(set(ls)) == 1]
            pair = [(ls, g) for ls, g in zip(labels, guided) if ls[1] == ls[2]]
            same_all, confusions_all = _compare((label, rules[key(g)]) for label, g in unanimous)
            result[split]["consensus"] = dict(
                grasps=len(agreed), agree=same, share=same / max(len(agreed), 1), confusions=dict(confusions.most_common()),
                labellers_pairwise={f"{a}-{b}": sum(ls[a] == ls[b] for ls in labels) for a, b in ((0, 1), (0, 2), (1, 2))},
                of=len(guided),
                unanimous=dict(grasps=len(unanimous), agree=same_all, share=same_all / max(len(unanimous), 1),
                               confusions=dict(confusions_all.most_common())),
                # the first labeller measured as the rules are, against the two guided labellers where they agree
                guided_pair=dict(grasps=len(pair), first_agrees=sum(ls[0] == ls[1] for ls, _ in pair),
                                 rules_agree=sum(rules[key(g)] == ls[1] for ls, g in pair)),
                kappa=_kappas(labels, [rules[key(g)] for g in guided]))
    return result


def thresholds(settings) -> Thresholds:
    """Thresholds with NAME=VALUE settings (SI units: N, m, rad; an integer count) on top of the defaults."""
    return dataclasses.replace(Thresholds(), **threshold_changes(settings))


def threshold_changes(settings) -> dict:
    """NAME=VALUE settings as {name: value}, each a Thresholds field (SI units: N, m, rad; an integer count)."""
    fields = {f.name: f.type for f in dataclasses.fields(Thresholds)}
    changes = {}
    for setting in settings:
        name, eq, value = setting.partition("=")
        if not eq or name not in fields:
            raise ValueError(f"--threshold {setting!r}: NAME=VALUE with NAME one of {', '.join(fields)}")
        try:
            changes[name] = (int if fields[name] in (int, "int") else float)(value)
        except ValueError:
            raise ValueError(f"--threshold {setting!r}: {value!r} is not a number") from None
        if not (np.isfinite(changes[name]) and changes[name] >= 0):
            raise ValueError(f"--threshold {setting!r}: must be a finite number, 0 or more")
    return changes


def sample(ds, n: int, seed: int, split: str | None = None, exclude=()) -> list[dict]:
    """`n` successes of a data set, spread over its kinds and sizes as evenly as `n` allows (the kinds
    that get one more drawn at random; fewer where a kind has fewer successes than its share), each split
    at random into tune or held-out, half and half, or all into `split`; none whose grasp id is in `exclude`
    (a grasp id is the same grasp in every data set collected on the same settings)."""
    if split is not None and split not in SPLITS:
        raise ValueError(f"--split {split!r}; valid: {', '.join(SPLITS)}")
    rng = np.random.default_rng(seed)
    rows = np.flatnonzero(ds["success"] & ~np.isin(ds["grasp_id"], list(exclude)))
    kinds = np.char.add(np.char.add(ds["object"][rows], "/"), ds["size"][rows])
    groups = sorted(set(kinds))
    if not 0 < n <= len(rows):
        raise ValueError(f"--n must be in [1, {len(rows)}] (the data set's successes"
                         + (", less those excluded" if len(exclude) else "") + f"), got {n}")
    counts = np.full(len(groups), n // len(groups))
    counts[rng.choice(len(groups), n % len(groups), replace=False)] += 1
    drawn = []
    for group, count in zip(groups, counts):
        members = rows[kinds == group]
        drawn.extend(rng.choice(members, min(count, len(members)), replace=False))
    splits = np.resize(np.array(SPLITS if split is None else [split]), len(drawn))[rng.permutation(len(drawn))]
    grasp_ids = ds["grasp_id"]
    return [dict(grasp_id=int(grasp_ids[r]), kind=f"{ds['object'][r]}/{ds['size'][r]}", split=str(split),
                 label="", note="") for r, split in zip(drawn, splits)]


def sheets(reference: dict, root: Path, out: Path, per_sheet: int = 2, width: int = VIEW_PX[0],
           height: int = VIEW_PX[1]) -> list:
    """PNG sheets of the grasps' pictures, captioned with the grasp id only."""
    from mogx.analysis.render import Replayer
    from mogx.analysis import plots

    out.mkdir(parents=True, exist_ok=True)
    written = []
    for name, source in reference["datasets"].items():
        ds = mogx_dataset.open(root / source["dir"])
        replayer = Replayer(ds.config)
        grasps = [g for g in reference["grasps"] if g["dataset"] == name]
        row_of = {int(i): r for r, i in enumerate(ds["grasp_id"])}  # one read of the id column per data set
        for start in range(0, len(grasps), per_sheet):
            images, captions = [], []
            for g in grasps[start: start + per_sheet]:
                if int(g["grasp_id"]) not in row_of:
                    raise ValueError(f"grasp {g['grasp_id']} is not in data set {name!r} ({source['dir']})")
                row = row_of[int(g["grasp_id"])]
                kind = ds.read("object", [row])[0]
                image, _ = replayer.render(kind, ds.read("size", [row])[0], g["grasp_id"],
                                           ds.read("held_mask", [row])[0], width, height)
                images.append(image)
                captions.append(f"#{g['grasp_id']} {kind}: below | side | front")
            path = out / f"{name}_{start // per_sheet:02d}.png"
            plots.image_sheet(images, captions, path)  # at the views' own pixels: the arrows are read off them
            written.append(path)
        ds.close()
    return written


def write_sample(data_dir: Path, n: int, seed: int, command: str | None, out: Path, split: str | None = None,
                 exclude=()) -> int:
    if out.exists():
        raise FileExistsError(f"{out} exists; sample writes a new file only (its labels would be lost)")
    if not command:
        raise ValueError("sample needs --command: the command that collects the data set, its source")
    excluded = [g["grasp_id"] for g in load(*exclude)["grasps"]] if exclude else []
    with mogx_dataset.open(data_dir) as ds:
        grasps = sample(ds, n, seed, split, excluded)
    name = data_dir.name
    for g in grasps:
        g["dataset"] = name
    flags = (f" --split {split}" if split else "") + "".join(f" --exclude {path}" for path in exclude)
    reference = dict(about=f"drawn by: python -m mogx.analysis.reference sample {data_dir} --n {n} --seed {seed}{flags}",
                     datasets={name: dict(dir=str(data_dir), command=command)}, grasps=grasps)
    out.write_text(json.dumps(reference, indent=1) + "\n")
    print(f"{out}: {len(grasps)} grasps to label")
    return 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m mogx.analysis.reference", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("action", help="sample, sheets or agree")
    p.add_argument("labels", nargs="+", help="the reference set's JSON file(s) (sample: the data set's DIR)")
    p.add_argument("--n", type=int, default=60, help="sample: how many successes (default 60)")
    p.add_argument("--seed", type=int, default=0, help="sample: the draw's seed (default 0)")
    p.add_argument("--command", help="sample: the command that collects the data set (its source)")
    p.add_argument("--split", help=f"sample: put every drawn grasp in this split ({', '.join(SPLITS)})")
    p.add_argument("--exclude", action="append", default=[],
                   help="sample: leave out the grasps of this reference set's file (repeatable)")
    p.add_argument("--threshold", action="append", default=[], metavar="NAME=VALUE",
                   help="agree: a rule threshold other than today's (mogx.analysis.types.Thresholds; SI units, "
                        "radians), to measure the rules' sensitivity (repeatable)")
    p.add_argument("--view-px", metavar="WxH",
                   help=f"sheets: each view's size in pixels (default {VIEW_PX[0]}x{VIEW_PX[1]}; larger shows arrows "
                        "and parts better)")
    p.add_argument("--root", default=".", help="where the source data sets' dirs are (default .)")
    p.add_argument("--out", help="sheets: the directory to write; sample: the JSON file to write")
    args = p.parse_args(argv)
    if args.action not in ("sample", "sheets", "agree"):
        p.error(f"unknown action {args.action!r}; valid: sample, sheets, agree")
    if args.action in ("sample", "sheets") and not args.out:
        p.error(f"{args.action} needs --out")
    if args.action != "sample" and (args.split or args.exclude):
        p.error(f"--split and --exclude are sample's; {args.action} reads the splits written in the files")
    if args.action != "agree" and args.threshold:
        p.error("--threshold is agree's")
    if args.action != "sheets" and args.view_px:
        p.error("--view-px is sheets'")
    width, x, height = (args.view_px or "{}x{}".format(*VIEW_PX)).partition("x")
    if not (x and width.isdigit() and height.isdigit() and 64 <= int(width) <= 2000 and 64 <= int(height) <= 2000):
        p.error(f"--view-px {args.view_px!r}: WxH, each 64-2000 pixels (for example 640x580)")
    try:
        changes = threshold_changes(args.threshold)  # before any file is read: a bad setting is named first
        if args.action == "sample":
            if len(args.labels) != 1:
                raise ValueError(f"sample draws from one data set's DIR, got {len(args.labels)}: {args.labels}")
            return write_sample(Path(args.labels[0]), args.n, args.seed, args.command, Path(args.out), args.split,
                                args.exclude)
        reference = load(*args.labels)
        root = Path(args.root)
        if args.action == "sheets":
            for path in sheets(reference, root, Path(args.out), width=int(width), height=int(height)):
                print(path)
            return 0
        result = agreement(reference, rule_labels(reference, root, changes))
    except (FileNotFoundError, FileExistsError, ValueError) as error:
        p.error(str(error))
    print(json.dumps(result, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
