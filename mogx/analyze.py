"""`python -m mogx.analyze DIR`: from a mogx data set to candidate types, the paper's 12 types and a report.

    python -m mogx.analyze runs/demo                    # writes runs/demo/report/index.html
    python -m mogx.analyze runs/paper --method hdbscan --render 4 --out report_paper
    python -m mogx.analyze runs/demo --explain 10000003    # one grasp: each type's conditions, held or failed

Writes to REPORT_DIR: labels.h5 (per successful grasp: cluster id, type counts,
label; join it with `mogx.dataset.open(DIR).join(REPORT_DIR / "labels.h5")`),
the plots (PNG), rendered example grasps per type and per cluster, summary.json
and index.html. docs/types.md gives the labelling rules.
"""

import argparse
import dataclasses
import html
import json
import os
import string
import sys
from collections import Counter
from pathlib import Path

import h5py
import numpy as np

from mogx import dataset as mogx_dataset
from mogx.analysis import cluster as clustering
from mogx.analysis import plots
from mogx.analysis.features import feature_matrix, feature_names, grasp_records
from mogx.analysis.types import (PAPER_BARRETT_TYPES, PAPER_NAMES, TYPES, UNLABELLED, closest, explain, hand_thresholds,
                                 grasp_of, label_all, label_name, one_short, primary_type)
from mogx.errors import UsageError
from mogx.runspec import stream_name

LABELS_FILE = "labels.h5"
LABELS_SCHEMA = "mogx-labels/1"
MAX_HELD_BIN = 6  # the held-count plot's last bin is "6 or more"


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m mogx.analyze", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("dir", help="a data set directory (or its grasps.h5) written by mogx.collect")
    p.add_argument("--out", help="report directory (default DIR/report)")
    p.add_argument("--method", default="kmeans", help=f"clustering: {', '.join(clustering.METHODS)} (default kmeans)")
    p.add_argument("--k", type=int, help="clusters for kmeans/agglomerative (default: best silhouette in 2-12)")
    p.add_argument("--render", type=int, default=3, help="rendered examples per type and per cluster (0: none)")
    p.add_argument("--seed", type=int, default=0, help="clustering seed")
    p.add_argument("--explain", type=int, metavar="GRASP_ID",
                   help="print each type's conditions for one grasp, held or failed, with the measured values")
    return p


def explain_grasp(data_dir, grasp_id: int) -> str:
    with open_dataset(data_dir) as ds:
        where = np.flatnonzero(ds["grasp_id"] == grasp_id)
        if not len(where):
            ids = ds["grasp_id"][ds["success"]]
            raise UsageError(f"no grasp {grasp_id} in {ds.path}; its successful grasp ids include "
                             f"{', '.join(map(str, ids[:10]))}")
        records = grasp_records(ds, where)
        held, diverged = int(records["held_count"][0]), bool(ds.read("diverged", where)[0])
        version = ds.version
    head = f"grasp {grasp_id}: {records['object'][0]} {records['size'][0]}, {held} held"
    if diverged or held < 2:
        why = "its simulation diverged" if diverged else f"it held {held} object{'s' if held != 1 else ''}"
        return (f"{head}\nnot a success: {why}. The types describe successes, grasps that hold two or more "
                f"objects in the air; this one has none to explain.")
    return f"{head} (schema {version}, joints, contacts and forces read after the hold)\n" + explain(grasp_of(records, 0, hand=ds.hand))


def open_dataset(path) -> mogx_dataset.Dataset:
    try:
        return mogx_dataset.open(path)
    except (FileNotFoundError, ValueError) as error:
        raise UsageError(str(error)) from None


def stream_names(objects: np.ndarray, sizes: np.ndarray) -> np.ndarray:
    """Each row's stream name (mogx.runspec.stream_name)."""
    return np.array([stream_name(kind, size) for kind, size in zip(objects.astype(str), sizes.astype(str))])


def stream_table(ds) -> tuple[list[str], np.ndarray, np.ndarray, np.ndarray]:
    """Per kind and size: names, attempts, successes, held-count histogram (0 .. MAX_HELD_BIN+)."""
    success, held = ds["success"], np.minimum(ds["held_count"], MAX_HELD_BIN)
    name = stream_names(ds["object"], ds["size"])
    streams = list(dict.fromkeys(name))
    attempts = np.array([(name == s).sum() for s in streams])
    successes = np.array([success[name == s].sum() for s in streams])
    hist = np.array([np.bincount(held[name == s], minlength=MAX_HELD_BIN + 1) for s in streams])
    return streams, attempts, successes, hist


def write_labels(path: Path, records: dict, counts: np.ndarray, labels: list, primary: list,
                 result: clustering.Clustering, source: Path) -> None:
    """labels.h5: plain arrays and JSON attributes, written to a temp name and renamed."""
    tmp = path.with_name(path.name + f".tmp{os.getpid()}")
    with h5py.File(tmp, "w") as f:
        f.attrs.update(schema=LABELS_SCHEMA, types=json.dumps(TYPES), method=result.method, k=result.k,
                       seed=result.seed, stability_ari=result.stability_ari, source=str(source))
        f["grasp_id"] = records["grasp_id"]
        f["cluster"] = result.labels.astype(np.int32)
        f["type_counts"] = counts.astype(np.uint8)
        f["label"] = np.array(labels, dtype="S160")
        f["primary_type"] = np.array(primary, dtype="S32")
    os.replace(tmp, path)


def render_examples(replayer, records, x, groups: dict, n: int, path: Path) -> int:
    """A grid: for each named group of rows, its n most typical grasps (x: standardised features),
    replayed and drawn. Returns how many replays did not hold the recorded objects."""
    images, captions, mismatches = [], [], 0
    for members in groups.values():
        row_images, row_captions = [], []
        for i in clustering.typical(x, members, n):
            image, same = replayer.render(records["object"][i], records["size"][i], records["grasp_id"][i],
                                          records["held_mask"][i])
            mismatches += not same
            row_images.append(image)
            row_captions.append(f"{records['object'][i]} {records['size'][i]} #{records['grasp_id'][i]} "
                                f"held {records['held_count'][i]}")
        images.append(row_images)
        captions.append(row_captions)
    plots.image_grid(images, list(groups), path, captions)
    return mismatches


def contingency(clusters: np.ndarray, cluster_ids: list, has: np.ndarray, type_names: list) -> np.ndarray:
    """(clusters, types) counts of grasps in each cluster showing each type (or no type: unlabelled)."""
    shows = {t: has[:, TYPES.index(t)] for t in type_names if t != UNLABELLED}
    shows[UNLABELLED] = ~has.any(1)
    return np.array([[int(((clusters == c) & shows[t]).sum()) for t in type_names] for c in cluster_ids])


UNCOVERED_SHARE = 0.05  # a cluster this share of the successes or more, mostly unlabelled: a candidate type


def cluster_findings(result: clustering.Clustering, labels: "Labels") -> dict:
    """What the clustering says beside the rules: its agreement with their primary types (adjusted Rand
    index) and the clusters of UNCOVERED_SHARE of the successes or more that no rule type covers (most of
    their grasps unlabelled): candidate types the rules do not name."""
    from sklearn.metrics import adjusted_rand_score

    n = len(result.labels)
    unlabelled = ~labels.has.any(1)
    uncovered = []
    for c in sorted(set(result.labels.tolist())):
        members = result.labels == c
        if members.sum() >= UNCOVERED_SHARE * n and unlabelled[members].mean() > 0.5:
            uncovered.append(dict(cluster=int(c), grasps=int(members.sum()), share=float(members.mean()),
                                  unlabelled_share=float(unlabelled[members].mean())))
    return dict(rules_ari=float(adjusted_rand_score(labels.primary, result.labels)), uncovered=uncovered)


def paper_comparison(type_grasps: dict, n_success: int) -> list[dict]:
    rows = []
    for t in TYPES:
        n = type_grasps.get(t, 0)
        paper = t in PAPER_BARRETT_TYPES
        verdict = ("agrees: found" if n and paper else "agrees: not found" if not n and not paper
                   else "found, though the paper's Barrett did not show it" if n else "not found, though the paper saw it")
        rows.append(dict(type=t, name=PAPER_NAMES[t], paper_barrett=paper, grasps=n,
                         share=n / max(n_success, 1), verdict=verdict))
    return rows


def _check(ds, method: str, k: int | None, render: int, seed: int) -> np.ndarray:
    """The successful rows to analyse, once every argument is checked (UsageError otherwise)."""
    if method not in clustering.METHODS:
        raise UsageError(f"unknown --method {method!r}; valid methods: {', '.join(clustering.METHODS)}")
    if render < 0:
        raise UsageError(f"--render must be 0 or more, got {render}")
    if seed < 0:
        raise UsageError(f"--seed must be a non-negative integer, got {seed}")
    if k is not None and method == "hdbscan":
        raise UsageError("--k applies to kmeans and agglomerative; hdbscan finds its own number of clusters")
    if len(ds) == 0:
        raise UsageError(f"{ds.path} holds no grasps yet")
    if render:  # before any work: a missing OpenGL would otherwise crash after it
        from mogx.analysis.render import rendering_problem

        problem = rendering_problem()
        if problem:
            raise UsageError(problem)
    rows = np.flatnonzero(ds["success"] & ~ds["diverged"])
    if len(rows) < clustering.MIN_GRASPS:
        raise UsageError(f"{ds.path} holds {len(rows)} successful grasps; clustering needs at least "
                         f"{clustering.MIN_GRASPS}: collect more (python -m mogx.collect --attempts N)")
    return rows


@dataclasses.dataclass
class Labels:
    """The rules' reading of the successes."""
    counts: np.ndarray  # (grasps, len(TYPES)) type counts
    names: list  # each grasp's label
    primary: list  # each grasp's primary type
    closest: dict  # unlabelled grasp id -> its closest type and the conditions that failed
    one_short: dict  # type -> Counter of the one failed condition, over the grasps one short of it

    @property
    def has(self) -> np.ndarray:
        return self.counts > 0


def label(records: dict, hand) -> Labels:
    counts = label_all(records, hand=hand)
    grasps = [grasp_of(records, i, hand=hand) for i in range(len(records["grasp_id"]))]
    closest_types = {}
    for i in np.flatnonzero(~counts.any(1)):
        name, failed = closest(grasps[i])
        closest_types[int(records["grasp_id"][i])] = dict(closest=name, failed=[c.name for c in failed])
    short = {t: Counter() for t in TYPES}  # what keeps each type from the grasps one condition short of it
    for g in grasps:
        for name, condition in one_short(g).items():
            short[name][condition] += 1
    return Labels(counts, [label_name(c) for c in counts], [primary_type(c) for c in counts], closest_types, short)


def draw_figures(table: tuple, records, labels: Labels, result: clustering.Clustering, x: np.ndarray,
                 out: Path) -> dict:
    """The report's plots: title -> file. table: stream_table's."""
    streams, attempts, successes, hist = table
    name, has = stream_names(records["object"], records["size"]), labels.has
    type_share = np.array([has[name == s].mean(0) if (name == s).any() else np.zeros(len(TYPES)) for s in streams])
    type_grasps = {t: int(has[:, j].sum()) for j, t in enumerate(TYPES)}
    mean_held = {t: float(records["held_count"][has[:, j]].mean()) for j, t in enumerate(TYPES) if has[:, j].any()}
    cluster_ids = sorted(set(result.labels.tolist()))
    present = [t for t in TYPES if type_grasps[t]] + [UNLABELLED]
    table = contingency(result.labels, cluster_ids, has, present)
    combos = Counter(labels.names).most_common(20)
    return {
        "Success rate and objects held": plots.success_and_held(streams, attempts, successes, hist,
                                                                out / "success_held.png"),
        "Types and combinations": plots.type_frequencies(streams, type_share, combos, out / "types.png"),
        "Feature embedding": plots.embedding(clustering.embed_2d(x), result.labels, labels.primary,
                                             out / "embedding.png"),
        "Clusters against types": plots.contingency(table, cluster_ids, present, out / "contingency.png"),
        "Taxonomy": plots.taxonomy_tree(type_grasps, mean_held, out / "taxonomy.png"),
    }


# The hand parts whose press defines a type, so that its example is one where that press shows (a longer
# force arrow): the palm for the types held against it, the fingertips for the pinches, the link sides for
# the scissors, the link faces for the finger-finger clip; shape types without a palm have none
DEFINING_PARTS = {"cylindrical": ("palm",), "inverse_basket": ("palm",), "max": ("palm",),
                  "finger_palm_clip": ("palm",), "abduction_clip": ("side",),
                  "finger_finger_clip": ("proximal", "middle", "distal"), "fingertip_fingertip_pinch": ("tip",),
                  "fingertip_finger_pinch": ("tip",), "multi_finger_pinch": ("tip",)}
EXAMPLE_CANDIDATES = 5  # of the most typical grasps, the one whose defining press is strongest


def example_rows(labels: Labels, x: np.ndarray, part_names: tuple, hand_force_n: np.ndarray | None = None) -> dict:
    """type -> the row of its example. Of its grasps that show this type alone (where it has any) and are
    no other type's example, the EXAMPLE_CANDIDATES most typical (nearest the type's mean in the
    standardised features); of those, the one whose defining press (DEFINING_PARTS) is strongest, so that
    what defines the type is what the picture shows. hand_force_n: (grasps, objects, parts), or None."""
    has, examples, used = labels.has, {}, set()
    for j, t in enumerate(TYPES):
        members = np.flatnonzero(has[:, j])
        if not len(members):
            continue
        order = clustering.typical(x, members, len(members))
        alone = [i for i in order if has[i].sum() == 1 and labels.counts[i, j] == 1 and i not in used]
        fresh = [i for i in order if i not in used]
        candidates = (alone or fresh or list(order))[:EXAMPLE_CANDIDATES]
        if hand_force_n is not None and t in DEFINING_PARTS:
            parts = [p for p, name in enumerate(part_names) if name.split("_")[-1] in DEFINING_PARTS[t]]
            candidates = sorted(candidates, key=lambda i: -hand_force_n[i][:, parts].max())  # stable: typical first
        examples[t] = int(candidates[0])
        used.add(examples[t])
    return examples


def render_grasps(ds, records, labels: Labels, result: clustering.Clustering, x: np.ndarray, n: int,
                  out: Path) -> tuple[dict, dict, int]:
    """Typical grasps per type and per cluster, replayed and drawn: (figures, each type's example,
    replays that did not hold the recorded objects)."""
    from mogx.analysis.render import Replayer
    from mogx.models.render import save_png

    has = labels.has
    by_type = {PAPER_NAMES[t]: np.flatnonzero(has[:, j]) for j, t in enumerate(TYPES)}
    by_type["unlabelled"] = np.flatnonzero(~has.any(1))
    cluster_ids = sorted(set(result.labels.tolist()))
    by_cluster = {(f"cluster {c}" if c >= 0 else "noise"): np.flatnonzero(result.labels == c) for c in cluster_ids}
    replayer = Replayer(ds.config)  # shared: a grasp typical of a type and of a cluster is replayed once
    mismatches = render_examples(replayer, records, x, by_type, n, out / "grid_types.png")
    examples = {}
    for t, i in example_rows(labels, x, ds.hand.part_names, records.get("hand_force_n")).items():  # one typical example per type for the table against the paper
        image, _ = replayer.render(records["object"][i], records["size"][i], records["grasp_id"][i],
                                   records["held_mask"][i])
        save_png(image, out / f"example_{t}.png")
        examples[t] = dict(file=f"example_{t}.png", grasp_id=int(records["grasp_id"][i]))
    mismatches += render_examples(replayer, records, x, by_cluster, n, out / "grid_clusters.png")
    figures = {"Typical grasps per type": out / "grid_types.png", "Typical grasps per cluster": out / "grid_clusters.png"}
    return figures, examples, mismatches


def summarise(ds, rows, table: tuple, labels: Labels, result: clustering.Clustering, examples: dict,
              mismatches: int, forces: bool) -> dict:
    """summary.json: what the report shows, as plain JSON. table: stream_table's."""
    streams, attempts, successes, hist = table
    has = labels.has
    type_grasps = {t: int(has[:, j].sum()) for j, t in enumerate(TYPES)}
    return dict(dataset=str(ds.path), attempts=int(len(ds)), successes=int(len(rows)),
                streams=[dict(stream=s, attempts=int(a), successes=int(n), held_hist=h.tolist())
                         for s, a, n, h in zip(streams, attempts, successes, hist)],
                clustering=dict(method=result.method, k=result.k, k_silhouette=result.k_scores,
                                stability_ari=result.stability_ari, seed=result.seed,
                                **cluster_findings(result, labels)),
                types=type_grasps, combinations=dict(Counter(labels.names).most_common(20)),
                unlabelled=int((~has.any(1)).sum()), paper=paper_comparison(type_grasps, len(rows)),
                replay_mismatches=mismatches, examples=examples, forces=forces, schema_version=ds.version,
                unlabelled_closest=labels.closest,
                closest_counts=dict(Counter(c["closest"] for c in labels.closest.values()).most_common()),
                one_short={t: dict(c.most_common()) for t, c in labels.one_short.items()},
                features=feature_names(ds.hand), hand=ds.hand.name)


def analyze(data_dir, out: Path | None = None, method: str = "kmeans", k: int | None = None, render: int = 3,
            seed: int = 0, log=print) -> dict:
    """The report of a data set in `out` (default DIR/report): labels.h5, summary.json, plots, renders and
    index.html. Every argument is checked before anything is written."""
    with open_dataset(data_dir) as ds:
        out = Path(out) if out is not None else ds.path.parent / "report"
        rows = _check(ds, method, k, render, seed)
        log(f"{len(rows)} successful grasps of {len(ds)} attempts")
        records = grasp_records(ds, rows)
        t = hand_thresholds(ds.hand)
        features = feature_matrix(records, ds.hand, t.press_n, t.opposed_from_rad)
        try:
            result = clustering.cluster(features, method, k, seed)
        except ValueError as error:
            raise UsageError(str(error)) from None
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            raise UsageError(f"cannot write to --out {out}: {error.strerror}") from None
        forces = "hand_force_n" in records
        if not forces:
            log(f"schema {ds.version}: no contact forces; every touch counts as a press (re-collect for schema 2)")
        labels = label(records, ds.hand)
        log(f"{method}: {result.k} clusters, stability (ARI over refits) {result.stability_ari:.2f}")
        write_labels(out / LABELS_FILE, records, labels.counts, labels.names, labels.primary, result, ds.path)
        x = clustering.standardise(features)
        table = stream_table(ds)  # read once: per kind and size, attempts, successes, held counts
        figures = draw_figures(table, records, labels, result, x, out)
        examples, mismatches = {}, 0
        if render:
            log(f"rendering up to {render} grasps per type and per cluster (replayed on native)")
            grids, examples, mismatches = render_grasps(ds, records, labels, result, x, render, out)
            figures.update(grids)
        summary = summarise(ds, rows, table, labels, result, examples, mismatches, forces)
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    (out / "index.html").write_text(report_page(summary, figures, out))
    log(f"report: {out / 'index.html'}")
    return summary


PAGE = string.Template((Path(__file__).parent / "analysis" / "report.html").read_text())


def report_page(summary: dict, figures: dict, out: Path) -> str:
    """index.html from the page template (mogx/analysis/report.html) and the summary."""
    e = html.escape
    rows = "".join(f"<tr><td>{e(s['stream'])}</td><td>{s['attempts']}</td><td>{s['successes']}</td>"
                   f"<td>{s['successes'] / max(s['attempts'], 1):.1%}</td><td>{e(str(s['held_hist']))}</td></tr>"
                   for s in summary["streams"])

    def example(t):
        x = summary["examples"].get(t)
        return f"<img src='{e(x['file'])}' width='360'><br>#{x['grasp_id']}" if x else "(none)"

    def short_row(p):
        failed = summary["one_short"][p["type"]]
        top = "; ".join(f"{condition} ({n})" for condition, n in list(failed.items())[:3])
        return f"<tr><td>{e(p['name'])}</td><td>{p['grasps']}</td><td>{sum(failed.values())}</td><td>{e(top)}</td></tr>"

    paper = "".join(f"<tr><td>{e(p['name'])}</td><td>{'example' if p['paper_barrett'] else 'N/A'}</td>"
                    f"<td>{p['grasps']}</td><td>{p['share']:.1%}</td><td>{example(p['type'])}</td>"
                    f"<td>{e(p['verdict'])}</td></tr>" for p in summary["paper"])
    forces = ("" if summary["forces"] else f" This data set (schema {summary['schema_version']}) has no contact "
              "forces: every touch counted as a press, so the function types are read from touches only.")
    c = summary["clustering"]
    return PAGE.substitute(
        dataset=e(summary["dataset"]), attempts=summary["attempts"], successes=summary["successes"],
        unlabelled=summary["unlabelled"],
        near=", ".join(f"{e(k)} {n}" for k, n in summary["closest_counts"].items()) or "none",
        forces=forces, method=e(c["method"]), k=c["k"], stability=f"{c['stability_ari']:.2f}",
        mismatches=summary["replay_mismatches"], stream_rows=rows, found=sum(1 for p in summary["paper"] if p["grasps"]),
        paper_rows=paper, one_short_rows="".join(short_row(p) for p in summary["paper"]),
        combination_rows="".join(f"<tr><td>{e(c)}</td><td>{n}</td></tr>" for c, n in summary["combinations"].items()),
        unlabelled_rows="".join(f"<tr><td>#{g}</td><td>{e(PAPER_NAMES[c['closest']])}</td>"
                                f"<td>{e('; '.join(c['failed']))}</td></tr>"
                                for g, c in list(summary["unlabelled_closest"].items())[:30]),
        figures="".join(f"<h3>{e(title)}</h3><img src='{e(os.path.relpath(path, out))}' style='max-width:100%'>"
                        for title, path in figures.items()))


def main(argv=None) -> int:
    parser = _parser()
    args = parser.parse_args(argv)
    try:
        if args.explain is not None:
            print(explain_grasp(args.dir, args.explain), flush=True)
        else:
            analyze(args.dir, args.out and Path(args.out), args.method, args.k, args.render, args.seed)
    except UsageError as error:
        parser.error(str(error))
    except BrokenPipeError:  # the reader went away (`| head`): what it read is all it wanted
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # so the exit's flush cannot fail again
    return 0


if __name__ == "__main__":
    sys.exit(main())
