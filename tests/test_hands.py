"""Hands as data: each hand against its source's numbers, the random walk per finger, determinism per
grasp id on each hand, stable physics, the rules on hand-built grasps of the new hands, and --hand."""

import dataclasses
import json
import subprocess
import sys
import xml.etree.ElementTree as ET

import jax
import jax.numpy as jp
import numpy as np
import pytest

from mogx.analysis.types import Thresholds, grasp_types, label_name, read_grasp
from mogx.models import hands
from mogx.models.hand_kinematics import hand_alone
from mogx.models.hands import robotiq3f, shadow
from mogx.models.scene import SceneConfig
from mogx.rollout import policy, record
from mogx.rollout.config import GraspConfig
from mogx.rollout.engine import GraspEngine
from mogx.rollout.settings import kind_configs

NEW_HANDS = ("shadow", "robotiq3f")
SHORT = dict(stop_ticks=(5, 12), hold_s=0.12, n_piles=2, lift_height_m=0.06)


def _anchor_distance(model, data, a: str, b: str) -> float:
    return float(np.linalg.norm(data.xanchor[model.joint(a).id] - data.xanchor[model.joint(b).id]))


def _posed(name: str, joints: dict | None = None):
    import mujoco

    model = hand_alone(name)
    data = mujoco.MjData(model)
    for joint, value in (joints or {}).items():
        data.qpos[model.jnt_qposadr[model.joint(joint).id]] = value
    mujoco.mj_kinematics(model, data)
    return model, data


# --- each hand against its source ---------------------------------------------------------------------
def _xml_bodies(path) -> dict:
    return {b.get("name"): b for b in ET.parse(path).getroot().iter("body")}


def test_the_shadow_hand_keeps_its_package_kinematics():
    """Joint ranges and link lengths as gymnasium-robotics' robot.xml gives them, once mounted."""
    root = ET.parse(shadow.ASSETS / "robot_touch_sensors_92.xml").getroot()
    ranges = {j.get("name"): tuple(map(float, j.get("range").split())) for j in root.iter("joint")}
    model, data = _posed("shadow")
    P = shadow.P
    for joint in shadow.JOINTS:
        np.testing.assert_allclose(model.jnt_range[model.joint(joint).id],
                                   ranges[joint.removeprefix(shadow.MOUNT_PREFIX)], atol=1e-9)
    bodies = _xml_bodies(shadow.ASSETS / "robot_touch_sensors_92.xml")
    offset = lambda body: float(np.linalg.norm(np.array(bodies[shadow.PACKAGE_PREFIX + body].get("pos").split(), float)))
    for f in shadow.FINGERS:  # knuckle (J3, J2) -> middle (J1) -> distal (J0): the proximal and middle lengths
        assert offset(f"{f}middle") == pytest.approx(shadow.FINGER_LINKS_M[0])
        assert offset(f"{f}distal") == pytest.approx(shadow.FINGER_LINKS_M[1])
        J = f"{P}{f.upper()}J"
        assert _anchor_distance(model, data, J + "2", J + "1") == pytest.approx(shadow.FINGER_LINKS_M[0], abs=1e-9)
        assert _anchor_distance(model, data, J + "1", J + "0") == pytest.approx(shadow.FINGER_LINKS_M[1], abs=1e-9)
        tip = data.site(f"{P}S_{f}tip").xpos
        distal = data.xanchor[model.joint(J + "0").id]
        assert np.linalg.norm(tip - distal) == pytest.approx(shadow.FINGER_LINKS_M[2], abs=1e-3)
    assert model.body_subtreemass[model.body(shadow.SHADOW.palm_body).id] == pytest.approx(0.611, abs=1e-3)


def test_the_robotiq_gripper_keeps_its_package_geometry_and_the_ros_ranges():
    bodies = _xml_bodies(robotiq3f.ASSETS / "robotiq_gripper_s.xml")
    model, data = _posed("robotiq3f")
    R = robotiq3f.PREFIX
    for finger in robotiq3f.FINGERS.values():
        link_2 = np.array(bodies[f"{finger}_link_2"].get("pos").split(), float)
        link_3 = np.array(bodies[f"{finger}_link_3"].get("pos").split(), float)
        j = lambda i: f"{R}{finger}_joint_{i}"
        assert _anchor_distance(model, data, j(1), j(2)) == pytest.approx(np.linalg.norm(link_2), abs=1e-9)
        assert _anchor_distance(model, data, j(2), j(3)) == pytest.approx(np.linalg.norm(link_3), abs=1e-9)
        for i, (lo, hi) in enumerate(robotiq3f.JOINT_RANGES_RAD, start=1):
            np.testing.assert_allclose(model.jnt_range[model.joint(j(i)).id], (lo, hi))
    # ROS-Industrial's corrected scissor limits about the parallel pose: -0.1784 / +0.192 rad
    lo, hi = model.jnt_range[model.joint(R + "palm_finger_1_joint").id]
    assert (lo - robotiq3f.SCISSOR_PARALLEL_RAD, hi - robotiq3f.SCISSOR_PARALLEL_RAD) == pytest.approx((-0.1784, 0.192))
    assert model.body_subtreemass[model.body(robotiq3f.ROBOTIQ3F.palm_body).id] == pytest.approx(1.8135, abs=1e-3)


@pytest.mark.parametrize("name", NEW_HANDS)
def test_a_hand_hangs_palm_down_with_its_fingers_below_the_wrist(name):
    """Open, every fingertip is below the wrist and the palm's face between them (the palm frame's z
    points down, out of the palm)."""
    hand = hands.hand(name)
    model, data = _posed(name, hand.pose(0.0, hand.opposition.range_rad[0]))
    palm = model.body(hand.palm_body).id
    assert data.xmat[palm].reshape(3, 3)[:, 2] @ [0, 0, -1] == pytest.approx(1.0)
    wrist_z = data.xpos[palm][2]
    for finger in hand.fingers:
        assert data.site(finger.tip_site).xpos[2] < wrist_z - hand.palm_face_m + 0.03, finger.name


@pytest.mark.parametrize("name", hands.NAMES)
def test_the_description_names_what_the_model_has(name):
    hand = hands.hand(name)
    model = hand_alone(name)
    for finger in hand.fingers:
        for joint, _ in finger.pose:
            model.joint(joint)
        for actuator, _ in finger.actuators:
            model.actuator(actuator)
        for link in finger.links:
            for geom in link.geoms:
                assert model.geom_contype[model.geom(geom).id] == 2, geom  # collides as a hand geom
    touch = [i for i in range(model.nsensor) if model.sensor(i).name.startswith(hand.tactile_prefix)]
    assert len(touch) == hand.tactile_cells
    assert len(hand.part_names) == 2 + sum(len(f.links) + 2 for f in hand.fingers)


# --- the random walk, per finger ---------------------------------------------------------------------
@pytest.mark.parametrize("name", hands.NAMES)
def test_every_finger_walks_with_the_papers_frequencies_independently(name):
    hand = hands.hand(name)
    p = policy.params(GraspConfig(), hand)
    n_fingers = len(hand.fingers)
    start = jp.full(n_fingers, sum(hand.flex_range_rad) / 2)  # mid-range: no clipping
    keys = policy.grasp_keys(0, np.arange(200))
    steps = jax.vmap(lambda k: jax.vmap(lambda t: policy.walk_step(p, k, t, start) - start)(jp.arange(50)))(keys)
    steps = np.round(np.asarray(steps) / np.deg2rad(3.0)).reshape(-1, n_fingers)
    n = len(steps)  # 10,000 draws a finger
    for k in range(n_fingers):
        for value, q in ((1, 0.7), (-1, 0.1), (0, 0.2)):
            assert abs((steps[:, k] == value).mean() - q) < 5 * np.sqrt(q * (1 - q) / n), (hand.fingers[k].name, value)
    flexing = steps == 1
    both = (flexing[:, 0] & flexing[:, -1]).mean()
    assert abs(both - 0.49) < 5 * np.sqrt(0.49 * 0.51 / n)  # independent: 0.7 x 0.7


# --- determinism and stable physics on each hand --------------------------------------------------------
@pytest.fixture(scope="module", params=NEW_HANDS)
def hand_engine(request):
    grasp, scene = kind_configs("sphere", "large", {"n_objects": 12}, hand=request.param)
    grasp = dataclasses.replace(grasp, **SHORT)
    return GraspEngine(scene, grasp, seed=3, backend="native", batch_size=3)


def test_a_grasp_is_the_same_whatever_its_batch(hand_engine):
    ids = [4, 9, 2, 17]
    together = hand_engine.run(ids)
    alone = hand_engine.replay(9)
    for field in ("held_mask", "joint_angles_lifted", "contact_parts", "finger_target_final", "tactile"):
        np.testing.assert_array_equal(together[field][1], alone[field], err_msg=field)
    again = GraspEngine(hand_engine.scene, hand_engine.config, seed=3, backend="native", batch_size=1).run(ids[::-1])
    for field in together:
        np.testing.assert_array_equal(together[field], again[field][::-1], err_msg=field)


def test_a_hands_grasps_are_stable_and_shaped_by_the_hand(hand_engine):
    rows = hand_engine.run(np.arange(6))
    hand = hand_engine.hand
    assert not rows["diverged"].any()
    assert np.isfinite(rows["joint_angles_lifted"]).all()
    assert rows["contact_parts"].shape == (6, 12, len(hand.part_names))
    assert rows["joint_angles"].shape == (6, len(hand.joints))
    assert rows["tactile"].shape == (6, hand.tactile_cells)
    # nothing is flung: every object ends below the lifted hand's reach, none metres away
    _, data = hand_engine.replay(0, with_data=True)
    assert data.xpos[hand_engine.layout.object_bodies][:, 2].max() < 0.5


# --- the rules on hand-built grasps of the new hands, from the paper's words ------------------------------
def _grasp(hand_name, objects, flex=1.3, opposition=None, depth_mm=30.0, stopped=()):
    """A grasp record of any hand: every finger free-closed to `flex`, the opposition at `opposition` (its
    range's start by default), objects as {part: force_n} each, `stopped` fingers' targets ahead."""
    hand = hands.hand(hand_name)
    pose = hand.pose(flex, hand.opposition.range_rad[0] if opposition is None else opposition)
    joints = np.array([pose.get(j, 0.0) for j in hand.joints])
    n, parts = len(objects), hand.part_names
    force = np.zeros((n, len(parts)), np.float32)
    for i, obj in enumerate(objects):
        for part, f in obj.items():
            force[i, parts.index(part)] = f
    palm_pose = np.zeros((n, 7))
    palm_pose[:, 2], palm_pose[:, 3] = hand.palm_face_m + depth_mm / 1000, 1.0
    target = np.array([flex + (0.3 if f.name in stopped else 0.0) for f in hand.fingers])
    return dict(held_mask=np.ones(n, bool), held_contacts=np.zeros((n, n), bool), contact_parts=force > 0,
                joint_angles=joints, finger_target_final=target, hand_force_n=force,
                object_force_n=np.zeros((n, n), np.float32), held_pose_palm=palm_pose, hand=hand_name)


def _label(fields) -> str:
    hand = fields.pop("hand")
    t = Thresholds()
    return label_name(grasp_types(read_grasp(**fields, t=t, hand=hand), t))


def _shadow_grasp(objects, **kwargs):
    return _grasp("shadow", objects, **kwargs)


PRESS = 4.0


@pytest.mark.parametrize("objects,expected", [
    # "three or more fingertips", the thumb's among them facing the others: a tripod
    ([{"th_tip": PRESS, "ff_tip": PRESS, "mf_tip": PRESS}], "multi_finger_pinch"),
    # the thumb's tip and the index's tip, opposed: a fingertip-fingertip pinch
    ([{"th_tip": PRESS, "ff_tip": PRESS}], "fingertip_fingertip_pinch"),
    # two opposed fingers' link faces, no tip, no palm: a finger-finger clip
    ([{"th_middle": PRESS, "ff_middle": PRESS}], "finger_finger_clip"),
    # the sides of two neighbouring fingers: scissors
    ([{"ff_side": PRESS, "mf_side": PRESS}], "abduction_clip"),
    # one finger presses it against the palm
    ([{"palm": PRESS, "mf_proximal": PRESS}], "finger_palm_clip"),
    # the thumb's tip presses it on the index's middle link: a lateral pinch
    ([{"th_tip": PRESS, "ff_middle": PRESS}], "fingertip_finger_pinch"),
])
def test_shadow_hand_grasps_built_from_the_papers_words(objects, expected):
    assert _label(_shadow_grasp(objects)) == expected


REST = 0.15  # an object resting on a part: its weight
FIVE = ("ff", "mf", "rf", "lf", "th")


def test_a_shadow_wrap_with_the_thumb_beside_the_fingers_is_cylindrical():
    """Loosely adducted (the thumb's base turned beside the index), the palm and every finger's palmar
    faces on the objects, the fingers stopped on them: the cylindrical grasp."""
    objects = [{"palm": PRESS, **{f"{f}_proximal": PRESS for f in FIVE[:3]}},
               {"palm": REST, **{f"{f}_proximal": PRESS for f in FIVE[3:]}}]
    assert _label(_shadow_grasp(objects, flex=1.0, opposition=0.1, stopped=FIVE)) == "cylindrical"


def test_shadow_objects_out_on_the_curled_fingers_without_the_palm_are_a_cup():
    """All five curled far ("all fingers are bending upward to form a space"), the objects resting out on
    them, the palm free: a cup. With the thumb less curled it stands as a wall at the end of two
    fingers' rails: tracks."""
    objects = [{f"{f}_distal": REST for f in FIVE[:2]}, {f"{f}_distal": REST for f in FIVE[2:4]}]
    assert _label(_shadow_grasp(objects, flex=1.5, depth_mm=60.0)) == "cup"
    assert _label(_shadow_grasp(objects, flex=1.3, depth_mm=60.0)) == "tracks"


def test_shadow_objects_resting_near_the_palm_are_a_funnel():
    objects = [{"ff_proximal": REST, "palm": REST}, {"mf_proximal": REST}, {"th_proximal": REST}]
    assert _label(_shadow_grasp(objects, flex=1.0, depth_mm=25.0)) == "funnel"


@pytest.mark.parametrize("objects,expected", [
    ([{"b_tip": PRESS, "c_tip": PRESS, "a_tip": PRESS}], "multi_finger_pinch"),  # A's tip facing B's and C's
    ([{"b_side": PRESS, "c_side": PRESS}], "abduction_clip"),  # the scissor closes B on C
    ([{"palm": PRESS, "a_proximal": PRESS}], "finger_palm_clip"),
    ([{"a_tip": PRESS, "b_tip": PRESS}], "fingertip_fingertip_pinch"),  # A's tip against B's
    ([{"a_tip": PRESS, "b_middle": PRESS}], "fingertip_finger_pinch"),  # A's tip on B's middle link: lateral
    ([{"a_middle": PRESS, "b_middle": PRESS}], "finger_finger_clip"),  # two opposed links' faces, no tip, no palm
])
def test_robotiq_grasps_built_from_the_papers_words(objects, expected):
    # flexion 0.2: joint 1 at 0.33 rad, where A's pad faces B's and C's (142 deg apart)
    assert _label(_grasp("robotiq3f", objects, flex=0.2, opposition=robotiq3f.SCISSOR_PARALLEL_RAD)) == expected


def test_robotiq_objects_resting_near_the_palm_are_a_funnel():
    """Objects resting on the three proximal phalanges by the palm, the fingers half closed: a funnel."""
    objects = [{"a_proximal": REST, "palm": REST}, {"b_proximal": REST}, {"c_proximal": REST}]
    assert _label(_grasp("robotiq3f", objects, flex=0.6, opposition=robotiq3f.SCISSOR_PARALLEL_RAD,
                         depth_mm=25.0)) == "funnel"


def test_two_tripods_are_multiple_tripods_a_combination_the_barrett_lacks():
    objects = [{"th_tip": PRESS, "ff_tip": PRESS, "mf_tip": PRESS}, {"th_tip": PRESS, "rf_tip": PRESS, "lf_tip": PRESS}]
    assert _label(_shadow_grasp(objects)) == "multiple multi_finger_pinch"


def test_an_unopposed_thumb_pinches_nothing():
    """The thumb flat beside the index (little flexion): its tip does not face the fingers' tips."""
    assert "pinch" not in _label(_shadow_grasp([{"th_tip": PRESS, "ff_tip": PRESS}], flex=0.3))


# --- the command line --------------------------------------------------------------------------------
def _collect(*args):
    return subprocess.run([sys.executable, "-m", "mogx.collect", "--objects", "sphere", "--sizes", "large",
                           "--n-objects", "10", "--set", "stop_ticks=5,12", "--set", "hold_s=0.12",
                           "--set", "n_piles=2", "--quiet", *args], capture_output=True, text=True)


def test_the_hand_is_part_of_the_run_and_a_resume_with_another_is_refused(tmp_path):
    out = tmp_path / "run"
    done = _collect("--attempts", "3", "--batch", "3", "--hand", "shadow", "--out", str(out))
    assert done.returncode == 0, done.stderr
    recorded = json.loads((out / "run.json").read_text())["config"]
    assert recorded["hand"] == "shadow" and recorded["kind_settings"]["sphere_large"]["preshape_rad"] == 0.5
    import mogx.dataset

    with mogx.dataset.open(out) as ds:
        assert ds.hand.name == "shadow" and json.loads(ds.attrs["hand"])["name"] == "shadow"
        assert ds["contact_parts"].shape == (3, 10, len(shadow.SHADOW.part_names))
    other = _collect("--attempts", "3", "--batch", "3", "--out", str(out))
    assert other.returncode == 2 and "differs in: hand" in other.stderr
    with mogx.dataset.open(out) as ds:  # nothing lost
        assert len(ds) == 3


def test_an_unknown_hand_exits_2_naming_the_valid_ones(tmp_path):
    done = _collect("--attempts", "3", "--hand", "allegro", "--out", str(tmp_path / "x"))
    assert done.returncode == 2 and "valid: barrett, shadow, robotiq3f" in done.stderr
    assert not (tmp_path / "x").exists()


def test_a_barrett_lever_on_another_hand_is_refused():
    with pytest.raises(ValueError, match="BarrettHand's drive"):
        SceneConfig(hand="shadow", finger_stall_nm=1.0)


def test_the_record_takes_its_shapes_from_the_hand():
    for name in hands.NAMES:
        hand = hands.hand(name)
        assert record.BY_NAME["joint_angles"].shape_for(5, hand) == (len(hand.joints),)
        assert record.BY_NAME["hand_force_n"].shape_for(5, hand) == (5, len(hand.part_names))
        assert record.index("contact_parts", "palm", hand=hand).tolist() == [0]
