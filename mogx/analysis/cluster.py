"""Candidate grasp types by clustering the features (scikit-learn), and how stable they are.

    result = cluster(features, method="kmeans", seed=0)   # k by the best silhouette
    result.labels, result.k, result.stability_ari

Features are standardised first, so no unit outweighs another. Stability is the
mean adjusted Rand index between the clustering of all grasps and refits on
random 90 % subsamples with other seeds, compared on the grasps they share.
"""

import dataclasses

import numpy as np
from sklearn.cluster import HDBSCAN, AgglomerativeClustering, KMeans
from sklearn.metrics import adjusted_rand_score, silhouette_score
from sklearn.preprocessing import StandardScaler

METHODS = ("kmeans", "agglomerative", "hdbscan")
K_RANGE = (2, 12)  # at most the paper's 12 types
MIN_GRASPS = 5
STABILITY_REFITS = 5


@dataclasses.dataclass(frozen=True)
class Clustering:
    method: str
    labels: np.ndarray  # (N,) int, -1 for HDBSCAN's noise
    k: int  # clusters found (noise not counted)
    k_scores: dict  # k -> silhouette, for the methods that choose k
    stability_ari: float
    seed: int


def standardise(features: np.ndarray) -> np.ndarray:
    # constant columns (a feature no grasp varies in) stay 0 instead of NaN
    return np.nan_to_num(StandardScaler().fit_transform(features))


def _fit(method: str, x: np.ndarray, k: int | None, seed: int) -> np.ndarray:
    if method == "kmeans":
        return KMeans(n_clusters=k, n_init=10, random_state=seed).fit_predict(x)
    if method == "agglomerative":
        return AgglomerativeClustering(n_clusters=k, linkage="ward").fit_predict(x)
    return HDBSCAN(min_cluster_size=max(MIN_GRASPS, len(x) // 50), copy=True).fit_predict(x)


def choose_k(method: str, x: np.ndarray, seed: int) -> tuple[int, dict]:
    """The k in K_RANGE with the highest silhouette score (the stated criterion)."""
    scores = {}
    for k in range(K_RANGE[0], min(K_RANGE[1], len(x) - 1) + 1):
        labels = _fit(method, x, k, seed)
        if len(set(labels)) > 1:
            scores[k] = float(silhouette_score(x, labels, random_state=seed))
    if not scores:
        raise ValueError(f"{len(x)} grasps are too few to cluster")
    return max(scores, key=scores.get), scores


def stability(method: str, x: np.ndarray, labels: np.ndarray, k: int | None, seed: int) -> float:
    rng = np.random.default_rng(seed)
    scores = []
    for refit in range(STABILITY_REFITS):
        subset = np.sort(rng.choice(len(x), size=max(int(0.9 * len(x)), 2), replace=False))
        again = _fit(method, x[subset], k, seed + 1 + refit)
        scores.append(adjusted_rand_score(labels[subset], again))
    return float(np.mean(scores))


def cluster(features: np.ndarray, method: str = "kmeans", k: int | None = None, seed: int = 0) -> Clustering:
    """Clusters the grasps' features; k is chosen by silhouette unless given (not used by HDBSCAN)."""
    if method not in METHODS:
        raise ValueError(f"unknown clustering method {method!r}; valid methods: {', '.join(METHODS)}")
    if len(features) < MIN_GRASPS:
        raise ValueError(f"{len(features)} successful grasps are too few to cluster (at least {MIN_GRASPS})")
    if k is not None and not K_RANGE[0] <= k < len(features):
        raise ValueError(f"k must be in [{K_RANGE[0]}, {len(features) - 1}] for {len(features)} grasps, got {k}")
    x = standardise(features)
    scores = {}
    if method != "hdbscan" and k is None:
        k, scores = choose_k(method, x, seed)
    labels = _fit(method, x, k, seed)
    found = len(set(labels) - {-1})
    return Clustering(method, labels, found, scores, stability(method, x, labels, k, seed), seed)


def typical(x: np.ndarray, members: np.ndarray, n: int) -> np.ndarray:
    """Indices of the n members closest to the members' mean; x: standardised features."""
    members = np.asarray(members)
    if len(members) == 0:
        return members
    distance = np.linalg.norm(x[members] - x[members].mean(0), axis=1)
    return members[np.argsort(distance, kind="stable")[:n]]


def embed_2d(x: np.ndarray) -> np.ndarray:
    """A 2-D embedding for plots: the first two principal components of standardised features x."""
    from sklearn.decomposition import PCA

    return PCA(n_components=2, random_state=0).fit_transform(x)
