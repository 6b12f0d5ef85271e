"""Analysis: the type labeller on hand-built grasps, clustering, the report and the notebooks."""

import html
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import matplotlib.image
import mujoco
import numpy as np
import pytest
from scipy.optimize import minimize
from sklearn.datasets import make_blobs
from sklearn.metrics import adjusted_rand_score

import mogx.dataset
from mogx.analysis import cluster as clustering
from mogx.analysis.features import feature_matrix, feature_names, grasp_records, part_touch
from mogx.analysis.types import (PAPER_NAMES, TYPES, Thresholds, contained, function_conditions,
                                 grasp_of, grasp_types, label_name, one_short, shape_conditions)
from mogx.models.hands.barrett import barrett_constants as bh
from mogx.models.scene import SceneConfig, compile_scene
from mogx.rollout.config import GraspConfig
from mogx.models.hands.barrett import BARRETT
from mogx.models.hand_kinematics import finger_angles_rad
from mogx.rollout.evaluate import evaluate

PART_NAMES = BARRETT.part_names
from mogx.rollout.scene_state import SceneLayout, set_hand_pose

ROOT = Path(__file__).resolve().parents[1]
SCENE = SceneConfig("sphere", "large", n_objects=3)  # 32 mm spheres
RADIUS_M = 0.016


# --- hand-built grasps: set the joints, place spheres against chosen links, evaluate, label ----------
@pytest.fixture(scope="module")
def hand():
    model = compile_scene(SCENE)
    layout = SceneLayout.of(model, SCENE, GraspConfig().preshape_rad)
    geoms = [int(np.flatnonzero(model.geom_bodyid == b)[0]) for b in layout.object_bodies]
    return model, layout, geoms


def _posed(hand, spread_rad, flex_rad):
    model, layout, _ = hand
    data = mujoco.MjData(model)
    set_hand_pose(layout, data.qpos, 0.0, 0.0, 0.5, 0.0, spread_rad, np.asarray(flex_rad, float))
    objects = data.qpos[layout.object_qpos].reshape(-1, 7)
    objects[:] = [(0.6 + 0.1 * i, 0.6, 0.02, 1, 0, 0, 0) for i in range(len(objects))]  # parked outside the bin
    data.qpos[layout.object_qpos] = objects.ravel()
    mujoco.mj_kinematics(model, data)
    return data


def _place(hand, data, i, targets, start, depth_m=0.001):
    """Moves sphere i to where it overlaps each target geom by depth_m (as near as the geometry allows)."""
    model, layout, geoms = hand
    adr = layout.object_qpos.start + 7 * i

    def cost(p):
        data.qpos[adr: adr + 3] = p
        mujoco.mj_kinematics(model, data)
        return sum((mujoco.mj_geomDistance(model, data, geoms[i], g, 0.2, None) + depth_m) ** 2 for g in targets)

    best = minimize(cost, np.asarray(start, float), method="Nelder-Mead",
                    options=dict(xatol=1e-7, fatol=1e-14, maxiter=4000))
    cost(best.x)


def _palmar_start(hand, data, geom_name):
    model = hand[0]
    g = model.geom(geom_name).id
    return data.geom_xpos[g] + data.geom_xmat[g].reshape(3, 3)[:, 1] * (bh.PROXIMAL_HALF_THICK_M + RADIUS_M)


def _evaluate(hand, data):
    """(evaluation, hand parts each object touches, but 'other')."""
    model, layout, _ = hand
    mujoco.mj_forward(model, data)
    result = evaluate(model, data, layout, GraspConfig())
    touch = part_touch(result["contact_parts"])
    parts = [sorted(PART_NAMES[j] for j in np.flatnonzero(t) if PART_NAMES[j] != "other") for t in touch]
    return result, parts


def _geom(hand, name):
    return hand[0].geom(name).id


def _site(hand, data, name):
    return data.site_xpos[hand[0].site(name).id].copy()


# These placements overlap each sphere 1 mm into its links, statically: they check which parts evaluate
# reads and that its forces lie on exactly those parts; the labels from the paper's words are in test_types.py.
def _forces_on_touched_parts(result):
    touched = part_touch(result["contact_parts"])
    force = result["hand_force_n"]
    assert (force[~touched] == 0).all()  # a touch may carry no force; a force needs a touch
    assert ((result["object_force_n"] > 0) <= result["held_contacts"]).all()


def test_two_spheres_between_the_sides_of_f1_and_f2_touch_the_sides(hand):
    data = _posed(hand, 0.0, [0.6, 0.6, 0.0])
    for i, link in enumerate(("proximal", "distal")):
        a, b = _geom(hand, f"bh_f1_{link}_geom"), _geom(hand, f"bh_f2_{link}_geom")
        _place(hand, data, i, [a, b], (data.geom_xpos[a] + data.geom_xpos[b]) / 2)
    result, parts = _evaluate(hand, data)
    assert result["held_count"] == 2 and parts[:2] == [["f1_side", "f2_side"]] * 2
    _forces_on_touched_parts(result)


def test_a_sphere_on_the_palm_and_f3_touches_both(hand):
    data = _posed(hand, 0.0, [0.0, 0.0, 1.6])
    palm, f3 = _geom(hand, "bh_palm_geom"), _geom(hand, "bh_f3_proximal_geom")
    _place(hand, data, 0, [palm, f3], (data.geom_xpos[f3] + data.xpos[hand[0].body(bh.PALM_BODY).id]) / 2)
    result, parts = _evaluate(hand, data)
    assert parts[0] == ["f3_proximal", "palm"]
    _forces_on_touched_parts(result)


def test_a_chain_of_two_spheres_between_the_tips_of_f1_and_f3_touches_the_tips_and_each_other(hand):
    data = _posed(hand, 0.0, [1.25, 0.0, 1.25])
    tip1, tip3 = _site(hand, data, "bh_f1_tip"), _site(hand, data, "bh_f3_tip")
    _place(hand, data, 0, [_geom(hand, "bh_f1_distal_geom")], tip1 + 0.3 * (tip3 - tip1))
    _place(hand, data, 1, [_geom(hand, "bh_f3_distal_geom"), hand[2][0]], tip1 + 0.7 * (tip3 - tip1))
    result, parts = _evaluate(hand, data)
    assert parts[:2] == [["f1_tip"], ["f3_tip"]] and result["held_contacts"][0, 1]
    assert result["object_force_n"][0, 1] > 0
    _forces_on_touched_parts(result)


@pytest.mark.parametrize("spread_rad", [2.4, 0.0])
def test_spheres_in_the_curls_of_two_fingers_touch_one_finger_each(hand, spread_rad):
    data = _posed(hand, spread_rad, [2.0] * 3)
    for i, k in ((0, 1), (1, 3)):
        name = f"bh_f{k}_proximal_geom"
        _place(hand, data, i, [_geom(hand, name)], _palmar_start(hand, data, name))
    result, parts = _evaluate(hand, data)
    assert result["held_count"] == 2 and parts[0][0].startswith("f1_") and parts[1][0].startswith("f3_")
    _forces_on_touched_parts(result)


def test_a_sphere_resting_in_a_curled_finger_carries_its_weight_below_a_press(hand):
    """After the hand has held still for a second, the normal forces on a sphere lying in F3's curl add up to
    about its weight (more than one weight: two faces at an angle), well below a press."""
    model, layout, _ = hand
    data = _posed(hand, 0.0, [2.0] * 3)
    name = "bh_f3_proximal_geom"
    _place(hand, data, 1, [_geom(hand, name)], _palmar_start(hand, data, name), depth_m=0.0)
    data.ctrl[layout.wrist_ctrl] = data.qpos[layout.wrist_qpos]
    motors = [model.joint(j).qposadr[0] for j in bh.MOTOR_JOINTS]
    data.ctrl[layout.finger_ctrl] = data.qpos[motors]
    data.ctrl[layout.opposition_ctrl] = data.qpos[model.joint(bh.SPREAD_JOINTS[0]).qposadr[0]]
    mujoco.mj_step(model, data, 500)
    mujoco.mj_forward(model, data)
    result = evaluate(model, data, layout, GraspConfig())
    weight_n = model.body_mass[layout.object_bodies[1]] * 9.81
    assert result["held_mask"][1]
    assert weight_n <= result["hand_force_n"][1].sum() <= 2 * weight_n < Thresholds().press_n


def test_spheres_on_three_fingertips_of_a_partly_spread_claw_touch_the_tips(hand):
    data = _posed(hand, 1.0, [1.3] * 3)  # spread 57 deg, flexion 74 deg: a little past the preshape
    for i, k in enumerate(bh.FINGERS):
        g = _geom(hand, f"bh_f{k}_distal_geom")
        rot = data.geom_xmat[g].reshape(3, 3)  # start on the palmar side, just short of the tip
        _place(hand, data, i, [g], _site(hand, data, f"bh_f{k}_tip") + rot[:, 1] * RADIUS_M - rot[:, 0] * 0.008)
    result, parts = _evaluate(hand, data)
    assert parts == [["f1_tip"], ["f2_tip"], ["f3_tip"]]
    _forces_on_touched_parts(result)


def test_closing_directions_match_the_hand_model(hand):
    """The Barrett's finger angles (its closed form) against the model: each fingertip's direction from its
    proximal axis, in the palm plane."""
    model = hand[0]
    for spread in (0.0, 0.4, 1.0, np.pi / 2, 2.4, np.pi):
        data = _posed(hand, spread, [1.0, 1.0, 1.0])
        palm_rot = data.xmat[model.body(bh.PALM_BODY).id].reshape(3, 3)
        direction = []
        for k in bh.FINGERS:
            v = palm_rot.T @ (_site(hand, data, f"bh_f{k}_tip") - data.xpos[model.body(f"bh_f{k}_proximal").id])
            direction.append(v[:2] / np.linalg.norm(v[:2]))
        for a, b in ((1, 2), (1, 3), (2, 3)):
            measured = np.arccos(np.clip(direction[a - 1] @ direction[b - 1], -1, 1))
            angles = finger_angles_rad("barrett", np.zeros(len(BARRETT.joints)), spread)
            assert angles[a - 1, b - 1] == pytest.approx(measured, abs=1e-6)



# --- clustering ---------------------------------------------------------------------------------
@pytest.mark.parametrize("method", clustering.METHODS)
def test_clustering_recovers_planted_clusters(method):
    x, truth = make_blobs(n_samples=240, centers=4, n_features=6, cluster_std=0.6, random_state=3)
    result = clustering.cluster(x, method, seed=0)
    assert adjusted_rand_score(truth, result.labels) > 0.95
    assert result.k == 4 and result.stability_ari > 0.9


@pytest.mark.parametrize("method", clustering.METHODS)
def test_clustering_is_deterministic_for_a_seed(method):
    x, _ = make_blobs(n_samples=120, centers=3, n_features=5, cluster_std=2.5, random_state=1)
    a, b = clustering.cluster(x, method, seed=5), clustering.cluster(x, method, seed=5)
    np.testing.assert_array_equal(a.labels, b.labels)
    assert a.stability_ari == b.stability_ari


def test_clustering_refuses_bad_input():
    x = np.zeros((20, 3))
    with pytest.raises(ValueError, match="valid methods: kmeans, agglomerative, hdbscan"):
        clustering.cluster(x, "dbscan")
    with pytest.raises(ValueError, match="too few"):
        clustering.cluster(x[:3])
    with pytest.raises(ValueError, match="k must be in"):
        clustering.cluster(x, k=40)


# --- the report on a tiny real data set ------------------------------------------------------------
@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """24 default grasps on large spheres: seed 0 gives 7 successes (enough to cluster)."""
    out = tmp_path_factory.mktemp("tiny")
    subprocess.run([sys.executable, "-m", "mogx.collect", "--objects", "sphere", "--sizes", "large",
                    "--attempts", "24", "--seed", "0", "--quiet", "--out", str(out)], check=True)
    return out


def test_features_have_documented_names_and_are_finite(tiny):
    ds = mogx.dataset.open(tiny)
    records = grasp_records(ds, np.flatnonzero(ds["success"]))
    t = Thresholds()
    features = feature_matrix(records, ds.hand, t.press_n, t.opposed_from_rad)
    assert features.shape == (int(ds["success"].sum()), len(feature_names())) and np.isfinite(features).all()
    docs = (ROOT / "docs" / "types.md").read_text()
    for name in feature_names():  # docs/types.md documents each, finger k as "fk"
        assert f"`{re.sub(r'f[123]_', 'fk_', name)}`" in docs, name


@pytest.fixture(scope="module")
def report(tiny, tmp_path_factory):
    """The tiny data set's report, with a rendered grasp per type and per cluster."""
    report = tmp_path_factory.mktemp("report")
    subprocess.run([sys.executable, "-m", "mogx.analyze", str(tiny), "--out", str(report), "--render", "1"],
                   check=True, capture_output=True)
    return report


CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
# A page beside the report that loads it and reports, once every image has loaded or failed, which images
# did not load and which links did not resolve (served over HTTP: same origin, so the script can look in)
HARNESS = """<!doctype html><html><body><pre id="result">pending</pre>
<iframe id="report" src="index.html" style="width:1200px;height:800px"></iframe><script>
document.getElementById("report").onload = async () => {
  const doc = document.getElementById("report").contentDocument;
  const images = [...doc.images];
  await Promise.all(images.map(im => im.complete ? null : new Promise(done => { im.onload = im.onerror = done; })));
  const broken = images.filter(im => !(im.complete && im.naturalWidth > 0)).map(im => im.getAttribute("src"));
  const dead = [];
  for (const a of doc.querySelectorAll("a[href]")) {
    const r = await fetch(a.href, {method: "HEAD"}).catch(() => null);
    if (!r || !r.ok) dead.push(a.getAttribute("href"));
  }
  document.getElementById("result").textContent = JSON.stringify({images: images.length, broken, dead});
};
</script></body></html>"""


@pytest.mark.skipif(CHROMIUM is None, reason="needs Debian's chromium (apt-get install chromium), absent here")
def test_the_report_opens_in_a_browser_with_every_image_and_link(report, tmp_path):
    import functools
    import http.server
    import threading

    page = tmp_path / "site"
    shutil.copytree(report, page)
    (page / "harness.html").write_text(HARNESS)
    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(page))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        dom = subprocess.run([CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                              "--no-first-run", "--disable-background-networking", "--disable-component-update",
                              "--disable-sync", f"--user-data-dir={tmp_path / 'profile'}",
                              "--virtual-time-budget=20000", "--dump-dom",
                              f"http://127.0.0.1:{server.server_address[1]}/harness.html"],
                             capture_output=True, text=True, timeout=120).stdout
    finally:
        server.shutdown()
    found = re.search(r'<pre id="result">(.*?)</pre>', dom, re.S)
    assert found and found.group(1) != "pending", dom[-2000:]
    result = json.loads(html.unescape(found.group(1)))
    assert result["images"] >= 7 and not result["broken"] and not result["dead"], result


def test_analyze_writes_every_artefact(tiny, report):
    for name in ("labels.h5", "summary.json", "index.html", "success_held.png", "types.png", "embedding.png",
                 "contingency.png", "taxonomy.png", "grid_types.png", "grid_clusters.png"):
        assert (report / name).stat().st_size > 0, name
    for png in report.glob("*.png"):
        image = matplotlib.image.imread(png)[..., :3]
        assert image.std() > 0.01, f"{png.name} is blank"
    ds = mogx.dataset.open(tiny)
    labels = ds.join(report / "labels.h5")
    assert (labels["joined"] == ds["success"]).all()  # every success labelled, nothing else
    joined = labels["joined"]
    assert [label_name(c) for c in labels["type_counts"][joined]] == labels["label"][joined].tolist()
    assert (labels["cluster"][joined] >= -1).all() and (labels["cluster"][~joined] == -1).all()
    assert "against the paper" in (report / "index.html").read_text().lower()
    summary = json.loads((report / "summary.json").read_text())
    assert summary["replay_mismatches"] == 0 and summary["successes"] == int(ds["success"].sum())
    # a grasp one condition short of a type is not of that type: the two never count one grasp twice
    assert list(summary["one_short"]) == list(TYPES)
    for t, failed in summary["one_short"].items():
        assert summary["types"][t] + sum(failed.values()) <= summary["successes"], t
    assert "one condition short" in (report / "index.html").read_text().lower()
    # and grasp by grasp: the one condition named is the only one of that type the grasp fails, the grasp is
    # not of that type, and the report's counts are those grasps
    records = grasp_records(ds, np.flatnonzero(ds["success"]))
    counted, rules = {t: {} for t in TYPES}, Thresholds()
    for i in range(len(records["grasp_id"])):
        g = grasp_of(records, i)
        labelled = {t for t, c in zip(TYPES, grasp_types(g)) if c}
        rest = contained(g, rules)
        candidates = [shape_conditions(rest, rules)] if rest.held_count else []
        candidates += [function_conditions(g, group, rules) for group in g.groups]
        for t, condition in one_short(g).items():
            assert t not in labelled
            assert any([c.name for c in conds[t] if not c.held] == [condition] for conds in candidates if t in conds)
            counted[t][condition] = counted[t].get(condition, 0) + 1
    assert counted == summary["one_short"]


@pytest.mark.parametrize("args, message", [
    (["/no/such/dir"], "no mogx data set"),
    (["TINY", "--method", "spectral"], "valid methods: kmeans, agglomerative, hdbscan"),
    (["TINY", "--render", "-1"], "--render must be 0 or more"),
    (["TINY", "--seed", "-3"], "--seed must be a non-negative integer, got -3"),
    (["TINY", "--method", "hdbscan", "--k", "3"], "--k applies to kmeans and agglomerative"),
    (["TINY", "--k", "1", "--render", "0"], "k must be in [2, "),
    (["TINY", "--k", "-2", "--render", "0"], "k must be in [2, "),
])
def test_analyze_bad_input_exits_2_before_writing_anything(tiny, args, message, tmp_path):
    args = [str(tiny) if a == "TINY" else a for a in args]
    out = tmp_path / "report"
    result = subprocess.run([sys.executable, "-m", "mogx.analyze", *args, "--out", str(out)], capture_output=True,
                            text=True)
    assert result.returncode == 2 and message in result.stderr
    assert not out.exists()


def test_analyze_refuses_a_foreign_file_and_too_few_successes(tmp_path, tiny):
    foreign = tmp_path / "x.h5"
    foreign.write_bytes(b"not hdf5")
    result = subprocess.run([sys.executable, "-m", "mogx.analyze", str(foreign)], capture_output=True, text=True)
    assert result.returncode == 2 and "not an HDF5 file" in result.stderr
    few = tmp_path / "few"
    subprocess.run([sys.executable, "-m", "mogx.collect", "--objects", "sphere", "--sizes", "large", "--attempts",
                    "1", "--n-objects", "6", "--quiet", "--out", str(few)], check=True)
    result = subprocess.run([sys.executable, "-m", "mogx.analyze", str(few)], capture_output=True, text=True)
    assert result.returncode == 2 and "clustering needs at least" in result.stderr


@pytest.mark.parametrize("notebook", sorted(p.name for p in (ROOT / "experiments").glob("*.ipynb")))
def test_notebooks_run_top_to_bottom(tiny, notebook, monkeypatch):
    import nbclient
    import nbformat

    monkeypatch.setenv("MOGX_DATASET", str(tiny))
    nb = nbformat.read(ROOT / "experiments" / notebook, as_version=4)
    nbclient.NotebookClient(nb, timeout=600, kernel_name="python3",
                            resources={"metadata": {"path": str(ROOT / "experiments")}}).execute()


def test_analyze_checks_rendering_before_any_work(tiny, tmp_path):
    """Without a working OpenGL (here: GLX on a machine without a display) it exits 2 naming the package
    and the flag that skips renders, before writing anything; with --render 0 it writes the report."""
    env = {k: v for k, v in os.environ.items() if k != "DISPLAY"} | {"MUJOCO_GL": "glx"}
    report = tmp_path / "report"
    result = subprocess.run([sys.executable, "-m", "mogx.analyze", str(tiny), "--out", str(report)],
                            capture_output=True, text=True, env=env)
    assert result.returncode == 2 and "libosmesa6" in result.stderr and "--render 0" in result.stderr
    assert not report.exists()
    subprocess.run([sys.executable, "-m", "mogx.analyze", str(tiny), "--out", str(report), "--render", "0"],
                   check=True, capture_output=True, env=env)
    assert (report / "index.html").exists()


def test_explain_prints_each_types_conditions_for_one_grasp(tiny):
    ds = mogx.dataset.open(tiny)
    grasp_id = int(ds["grasp_id"][ds["success"]][0])
    result = subprocess.run([sys.executable, "-m", "mogx.analyze", str(tiny), "--explain", str(grasp_id)],
                            capture_output=True, text=True, check=True)
    for name in PAPER_NAMES.values():
        assert f"{name}: " in result.stdout
    assert "label: " in result.stdout and ("[x]" in result.stdout and "[ ]" in result.stdout)
    bad = subprocess.run([sys.executable, "-m", "mogx.analyze", str(tiny), "--explain", "7"],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "no grasp 7" in bad.stderr
    failed_id = int(ds["grasp_id"][~ds["success"]][0])
    failed = subprocess.run([sys.executable, "-m", "mogx.analyze", str(tiny), "--explain", str(failed_id)],
                            capture_output=True, text=True, check=True).stdout
    assert "not a success" in failed and "nan" not in failed and "closest" not in failed
    # read through a pipe that closes after a line: no traceback
    piped = subprocess.run(f"{sys.executable} -m mogx.analyze {tiny} --explain {grasp_id} | head -1", shell=True,
                           capture_output=True, text=True)
    assert piped.stdout.startswith(f"grasp {grasp_id}") and "Traceback" not in piped.stderr, piped.stderr


def test_reference_sample_spreads_over_kinds_is_seeded_and_never_overwrites(tiny, tmp_path):
    """The reference set's draw: the same seed draws the same successes, half tune and half held out; a
    file that exists (labels given by eye) is left untouched, and a bad --n exits 2 naming the range."""
    from mogx.analysis import reference

    ds = mogx.dataset.open(tiny)
    successes = set(ds["grasp_id"][ds["success"]].tolist())
    first, again = reference.sample(ds, 6, seed=3), reference.sample(ds, 6, seed=3)
    assert first == again and {g["grasp_id"] for g in first} <= successes and len({g["grasp_id"] for g in first}) == 6
    assert sorted(g["split"] for g in first) == ["held_out"] * 3 + ["tune"] * 3
    assert {g["kind"] for g in first} == {"sphere/large"}
    fresh = reference.sample(ds, 4, seed=3, split="held_out", exclude=[g["grasp_id"] for g in first])
    assert {g["split"] for g in fresh} == {"held_out"} and not {g["grasp_id"] for g in fresh} & {g["grasp_id"] for g in first}
    with pytest.raises(ValueError, match="--split 'test'; valid: tune, held_out"):
        reference.sample(ds, 4, seed=3, split="test")
    out = tmp_path / "labels.json"
    out.write_text("{}")
    cmd = [sys.executable, "-m", "mogx.analysis.reference", "sample", str(tiny), "--command", "python -m mogx.collect",
           "--out", str(out)]
    taken = subprocess.run(cmd, capture_output=True, text=True)
    assert taken.returncode == 2 and "exists" in taken.stderr and out.read_text() == "{}"
    out.unlink()
    too_many = subprocess.run(cmd + ["--n", "1000"], capture_output=True, text=True)
    assert too_many.returncode == 2 and "--n must be in [1, " in too_many.stderr and not out.exists()
    assert subprocess.run(cmd + ["--n", "4"], capture_output=True).returncode == 0
    assert len(reference.load(out)["grasps"]) == 4
    with pytest.raises(ValueError, match="grasps labelled twice"):
        reference.load(out, out)  # two files may not label one grasp twice
    other = tmp_path / "more.json"
    excluded = subprocess.run(cmd[:-1] + [str(other), "--n", "1000", "--exclude", str(out)], capture_output=True, text=True)
    assert excluded.returncode == 2 and "less those excluded), got 1000" in excluded.stderr and not other.exists()
    misplaced = subprocess.run([sys.executable, "-m", "mogx.analysis.reference", "agree", str(out), "--split", "tune"],
                               capture_output=True, text=True)
    assert misplaced.returncode == 2 and "--split and --exclude are sample's" in misplaced.stderr


def test_pictures_leave_out_the_force_arrows_of_contacts_between_hidden_geoms():
    """Seen from the camera under the lifted hand, a force arrow between two objects left in the bin filled
    the view as a blot; a contact that touches anything drawn keeps its arrow."""
    from mogx.analysis.render import _drop_hidden_contacts

    model = mujoco.MjModel.from_xml_string("""<mujoco><worldbody><geom name="floor" type="plane" size="1 1 .1"/>
        <body pos="0 0 .049"><freejoint/><geom name="a" size=".05"/></body>
        <body pos="0 0 .148"><freejoint/><geom name="b" size=".05"/></body></worldbody></mujoco>""")
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    assert data.ncon == 2  # floor-a and a-b
    option = mujoco.MjvOption()
    option.flags[mujoco.mjtVisFlag.mjVIS_CONTACTFORCE] = True
    hidden = {model.geom("floor").id, model.geom("a").id}
    with mujoco.Renderer(model, 32, 32) as renderer:
        renderer.update_scene(data, scene_option=option)
        _drop_hidden_contacts(renderer.scene, data, hidden)
        kept = {}
        for geom in renderer.scene.geoms[: renderer.scene.ngeom]:
            if geom.category == mujoco.mjtCatBit.mjCAT_DECOR:
                pair = {data.contact[geom.objid].geom1, data.contact[geom.objid].geom2}
                kept.setdefault(frozenset(pair), []).append(bool(geom.size.any()))
    assert kept[frozenset(hidden)] and not any(kept[frozenset(hidden)])  # floor-a: both hidden, emptied
    assert all(kept[frozenset({model.geom("a").id, model.geom("b").id})])  # a-b: b is drawn, kept


def test_reference_sheets_draw_each_grasp_with_its_id_only_and_name_a_grasp_not_in_the_data_set(tiny, tmp_path):
    """The pictures the labels are given from: two grasps a sheet, three views each, captioned with the grasp
    id and kind only (no rule's label); a grasp id the data set lacks exits 2 naming it."""
    import matplotlib.image

    from mogx.analysis import reference

    with mogx.dataset.open(tiny) as ds:
        grasps = reference.sample(ds, 3, seed=0)
    for g in grasps:
        g["dataset"] = "tiny"
    ref = dict(datasets={"tiny": dict(dir=str(tiny), command="python -m mogx.collect")}, grasps=grasps)
    written = reference.sheets(ref, Path("/"), tmp_path / "sheets", width=120, height=100)
    assert [p.name for p in written] == ["tiny_00.png", "tiny_01.png"]  # 2 + 1 grasps
    image = matplotlib.image.imread(written[0])
    # three views side by side at their own pixels (none resampled: arrows are read off them), not blank
    assert image.shape[1] == 3 * 120 and 2 * 100 < image.shape[0] < 2 * 100 + 2 * 40 and image.std() > 0.05
    path = tmp_path / "labels.json"
    ref["grasps"][0]["grasp_id"] = 999_999
    path.write_text(json.dumps(ref))
    missing = subprocess.run([sys.executable, "-m", "mogx.analysis.reference", "sheets", str(path), "--root", "/",
                              "--out", str(tmp_path / "more")], capture_output=True, text=True)
    assert missing.returncode == 2 and "grasp 999999 is not in data set 'tiny'" in missing.stderr
    tiny_views = subprocess.run([sys.executable, "-m", "mogx.analysis.reference", "sheets", str(path), "--out",
                                 str(tmp_path / "more"), "--view-px", "10x10"], capture_output=True, text=True)
    assert tiny_views.returncode == 2 and "--view-px '10x10'" in tiny_views.stderr
    not_sheets = subprocess.run([sys.executable, "-m", "mogx.analysis.reference", "agree", str(path), "--view-px",
                                 "640x580"], capture_output=True, text=True)
    assert not_sheets.returncode == 2 and "--view-px is sheets'" in not_sheets.stderr


def test_the_comparison_across_hands_has_the_papers_columns(tiny, tmp_path):
    """python -m mogx.compare: the 12 types and 16 combinations beside the paper's Human and Barrett
    columns (its N/A cells where the paper has them), with the data set's hand and counts."""
    from mogx.compare import PAPER_COMBINATIONS, main

    assert main([str(tiny), "--out", str(tmp_path), "--render", "0"]) == 0
    text = (tmp_path / "compare.md").read_text()
    columns = json.loads((tmp_path / "compare.json").read_text())
    assert columns[0]["hand"] == "barrett" and columns[0]["successes"] == int(mogx.dataset.open(tiny)["success"].sum())
    assert "| Max | Y | N/A |" in text and "| Funnel | Y | Y |" in text
    assert len(PAPER_COMBINATIONS) == 16 and sum(not barrett for *_, barrett in PAPER_COMBINATIONS) == 6
    assert "| Multiple tripods | Y | N/A |" in text and "| Cup & finger-palm clip | Y | Y |" in text
    assert sum(c["grasps"] for c in columns[0]["types"].values()) >= 1


def test_the_comparison_refuses_a_missing_data_set(tmp_path):
    done = subprocess.run([sys.executable, "-m", "mogx.compare", str(tmp_path / "none"), "--out", str(tmp_path / "o")],
                          capture_output=True, text=True)
    assert done.returncode == 2 and "no mogx data set" in done.stderr and not (tmp_path / "o").exists()
