"""The report's figures (matplotlib, Agg, PNG). Each function writes one file and returns its path."""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from mogx.analysis.types import FUNCTION_TYPES, PAPER_NAMES, SHAPE_TYPES, TYPES  # noqa: E402


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110, bbox_inches="tight")  # "tight": the legends outside the axes are kept
    plt.close(fig)
    return path


def success_and_held(streams: list[str], attempts: np.ndarray, successes: np.ndarray, held_hist: np.ndarray,
                     path: Path) -> Path:
    """Success rate per kind and size, and the held-count distribution (rows: streams; columns: 0, 1, ... held)."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 0.35 * len(streams) + 2))
    y = np.arange(len(streams))
    rate = successes / np.maximum(attempts, 1)
    a.barh(y, 100 * rate, color="tab:blue")
    for i, (r, s, n) in enumerate(zip(rate, successes, attempts)):
        a.text(100 * r, i, f" {s}/{n}", va="center", fontsize=8)
    a.set(yticks=y, yticklabels=streams, xlabel="success rate (%): two or more held", title="Success rate")
    a.invert_yaxis()
    share = held_hist / np.maximum(held_hist.sum(1, keepdims=True), 1)
    left = np.zeros(len(streams))
    colours = plt.cm.viridis(np.linspace(0, 1, held_hist.shape[1]))
    for count in range(held_hist.shape[1]):
        label = f"{count}" if count < held_hist.shape[1] - 1 else f"{count}+"
        b.barh(y, share[:, count], left=left, color=colours[count], label=label)
        left += share[:, count]
    b.set(yticks=y, yticklabels=streams, xlabel="share of attempts", title="Objects held")
    b.invert_yaxis()
    # beside the bars, not over them
    b.legend(title="objects held", fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return _save(fig, path)


def type_frequencies(streams: list[str], type_share: np.ndarray, combos: list[tuple[str, int]], path: Path) -> Path:
    """type_share: (streams, TYPES) share of successes showing each type; combos: (label, count), commonest first."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(15, max(4, 0.35 * max(len(streams), len(combos)) + 2)))
    im = a.imshow(100 * type_share, aspect="auto", cmap="magma_r", vmin=0, vmax=max(1, 100 * type_share.max()))
    a.set(xticks=range(len(TYPES)), yticks=range(len(streams)), yticklabels=streams,
          title="Types per kind and size (% of successes)")
    a.set_xticklabels([PAPER_NAMES[t] for t in TYPES], rotation=60, ha="right", fontsize=8)
    dark = 0.5 * max(1, 100 * type_share.max())  # magma_r darkens with the share: white text from half way
    for i, j in zip(*np.nonzero(type_share)):
        a.text(j, i, f"{100 * type_share[i, j]:.0f}", ha="center", va="center", fontsize=7,
               color="white" if 100 * type_share[i, j] > dark else "black")
    fig.colorbar(im, ax=a, fraction=0.03)
    names, counts = [c[0] for c in combos], [c[1] for c in combos]
    b.barh(range(len(combos)), counts, color="tab:green")
    b.set(yticks=range(len(combos)), title="Labels and combinations (all successes)", xlabel="grasps")
    b.set_yticklabels(names, fontsize=8)
    b.invert_yaxis()
    return _save(fig, path)


MARKERS = "os^vD<>pPX*h"


def embedding(xy: np.ndarray, clusters: np.ndarray, primary: list[str], path: Path) -> Path:
    """The features in 2-D: colour is the labelled type (one colour a type), the marker the cluster."""
    fig, a = plt.subplots(figsize=(10, 6))
    primary = np.asarray(primary)
    types = sorted(set(primary))
    colours = dict(zip(types, plt.cm.tab20(np.linspace(0, 1, max(len(types), 2)))))
    cluster_ids = sorted(set(clusters.tolist()))
    for ci, c in enumerate(cluster_ids):
        for t in types:
            m = (clusters == c) & (primary == t)
            if m.any():
                a.scatter(xy[m, 0], xy[m, 1], s=14, color=colours[t], marker=MARKERS[ci % len(MARKERS)], lw=0)
    a.set(title="Features, 2-D (PCA)", xlabel="PC 1", ylabel="PC 2")
    by_type = [plt.Line2D([], [], color=colours[t], marker="o", lw=0, label=PAPER_NAMES.get(t, t)) for t in types]
    by_cluster = [plt.Line2D([], [], color="grey", marker=MARKERS[ci % len(MARKERS)], lw=0,
                             label=f"cluster {c}" if c >= 0 else "noise") for ci, c in enumerate(cluster_ids)]
    first = a.legend(handles=by_type, title="colour: labelled type (shape first)", fontsize=7,
                     loc="upper left", bbox_to_anchor=(1.01, 1.0))
    a.add_artist(first)
    a.legend(handles=by_cluster, title="marker: cluster", fontsize=7, loc="lower left", bbox_to_anchor=(1.01, 0.0))
    return _save(fig, path)


def contingency(table: np.ndarray, cluster_ids: list[int], type_names: list[str], path: Path) -> Path:
    """table: (clusters, types) grasp counts."""
    fig, a = plt.subplots(figsize=(1 + 0.7 * len(type_names), 1.5 + 0.45 * len(cluster_ids)))
    a.imshow(table, aspect="auto", cmap="Blues")
    a.set(xticks=range(len(type_names)), yticks=range(len(cluster_ids)),
          yticklabels=[f"cluster {c}" if c >= 0 else "noise" for c in cluster_ids], title="Clusters x labelled types")
    a.set_xticklabels([PAPER_NAMES.get(t, t) for t in type_names], rotation=60, ha="right", fontsize=8)
    for i, j in np.ndindex(table.shape):
        if table[i, j]:
            a.text(j, i, str(table[i, j]), ha="center", va="center", fontsize=7,
                   color="white" if table[i, j] > table.max() / 2 else "black")
    return _save(fig, path)


def taxonomy_tree(type_counts: dict, mean_held: dict, path: Path) -> Path:
    """The paper's taxonomy: shape-based types by object quantity (here: mean held count, measured),
    function-based into clip (with and without the palm) and pinch; leaves show how often each was found."""
    shape = sorted(SHAPE_TYPES, key=lambda t: (mean_held.get(t, np.inf), SHAPE_TYPES.index(t)))
    clip_palm, clip_free = ["finger_palm_clip"], ["abduction_clip", "finger_finger_clip"]
    pinch = [t for t in FUNCTION_TYPES if "pinch" in t]
    fig, a = plt.subplots(figsize=(14, 6))
    a.axis("off")
    nodes = {"MOG types": (0.5, 0.92), "shape-based": (0.22, 0.72), "function-based": (0.72, 0.72),
             "clip": (0.6, 0.52), "pinch": (0.86, 0.52), "with palm": (0.52, 0.34), "without palm": (0.68, 0.34)}
    edges = [("MOG types", "shape-based"), ("MOG types", "function-based"), ("function-based", "clip"),
             ("function-based", "pinch"), ("clip", "with palm"), ("clip", "without palm")]
    leaves = {}
    for i, t in enumerate(shape):
        leaves[t] = (0.03 + i * 0.075, 0.1)
        edges.append(("shape-based", t))
    for parent, group, x0 in (("with palm", clip_palm, 0.5), ("without palm", clip_free, 0.63), ("pinch", pinch, 0.78)):
        for i, t in enumerate(group):
            leaves[t] = (x0 + i * 0.075, 0.1)
            edges.append((parent, t))
    nodes.update(leaves)
    for u, v in edges:
        a.plot(*zip(nodes[u], nodes[v]), color="grey", lw=1, zorder=1)
    for name, (x, y) in nodes.items():
        if name in leaves:
            n = type_counts.get(name, 0)
            text = PAPER_NAMES[name].replace(" (", "\n(").replace("-", "-\n", 1) + f"\n{n} grasp{'' if n == 1 else 's'}"
            if name in SHAPE_TYPES and n:
                text += f"\nheld {mean_held[name]:.1f}"
            colour = "tab:orange" if n else "lightgrey"
        else:
            text, colour = name, "tab:blue"
        a.text(x, y, text, ha="center", va="center", fontsize=7.5, zorder=2,
               bbox=dict(boxstyle="round", fc="white", ec=colour, lw=1.5))
    a.text(0.22, 0.2, "ordered by mean objects held", ha="center", fontsize=7, color="grey")
    key = [plt.Line2D([], [], marker="s", lw=0, markerfacecolor="white", markeredgecolor=c, markeredgewidth=1.5,
                      markersize=10, label=label)
           for c, label in (("tab:blue", "a branch of the paper's taxonomy"), ("tab:orange", "a type found here"),
                            ("lightgrey", "a type not found here"))]
    a.legend(handles=key, loc="upper left", fontsize=8, frameon=False)
    a.set(xlim=(-0.02, 1.0), ylim=(0.0, 1.0), title="MOG taxonomy (after the paper's figure), with what mogx found")
    return _save(fig, path)


def image_sheet(images: list[np.ndarray], captions: list[str], path: Path, caption_px: int = 28, dpi: int = 100) -> Path:
    """Images stacked top to bottom at their own pixels (none resampled), each under its caption: a sheet
    to read small things off, such as force arrows a centimetre long."""
    width = max(im.shape[1] for im in images)
    heights = [caption_px + im.shape[0] for im in images]
    fig = plt.figure(figsize=(width / dpi, sum(heights) / dpi), dpi=dpi)
    top = sum(heights)
    for image, caption, height in zip(images, captions, heights):
        top -= height
        h, w = image.shape[:2]
        ax = fig.add_axes((0, top / sum(heights), w / width, h / sum(heights)))
        ax.imshow(image, interpolation="nearest")
        ax.axis("off")
        fig.text(0.5, (top + h + caption_px / 2) / sum(heights), caption, ha="center", va="center", fontsize=11)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def image_grid(images: list[list[np.ndarray]], row_titles: list[str], path: Path, captions=None, dpi: int = 90) -> Path:
    """Rows of rendered grasps (empty rows say so)."""
    cols = max(1, max(len(r) for r in images))
    shapes = [im.shape for r in images for im in r]
    aspect = max((w / h for h, w, _ in shapes), default=4 / 3)  # three views side by side: about 3.4
    fig, axes = plt.subplots(len(images), cols, figsize=(2.6 * aspect * cols + 1, 2.8 * len(images)), squeeze=False)
    for i, row in enumerate(images):
        for j in range(cols):
            ax = axes[i, j]
            ax.axis("off")
            if j < len(row):
                ax.imshow(row[j])
                if captions:
                    ax.set_title(captions[i][j], fontsize=7)
            elif j == 0:
                ax.text(0.5, 0.5, "none found", ha="center", va="center", color="grey")
        axes[i, 0].text(-0.05, 0.5, row_titles[i], transform=axes[i, 0].transAxes, ha="right", va="center",
                        fontsize=9, rotation=0)
    fig.subplots_adjust(left=0.2)
    fig.savefig(path, dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    return path
