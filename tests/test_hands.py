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

from mogx.analysis.types import Thresholds, grasp_types, hand_thresholds, label_name, read_grasp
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


def test_each_shadow_fingers_pad_is_where_the_package_puts_its_touch_plate():
    """The package's own fingertip touch sites (Tch_fftip ... Tch_thtip) are plates on the distal pads: the
    fingers' at -y of their links, the thumb's at -x. The description's palmar side of each distal link,
    which names the contact parts and reads the opposition, is that plate's side."""
    model = hand_alone("shadow")
    for finger in shadow.SHADOW.fingers:
        distal = finger.links[-1]
        plate = model.site_pos[model.site(f"{shadow.P}Tch_{finger.name}tip").id]
        across = plate - (plate @ distal.along) * np.asarray(distal.along)
        assert across / np.linalg.norm(across) @ distal.palmar == pytest.approx(1.0), finger.name
    # and the thumb's tip curls towards its pad: THJ0 at -1 rad moves the tip to -x in the middle link's frame
    model, data = _posed("shadow", {shadow.P + "THJ0": -1.0})
    middle = model.body(shadow.P + "thmiddle").id
    tip = data.xmat[middle].reshape(3, 3).T @ (data.site(shadow.P + "S_thtip").xpos - data.xpos[middle])
    assert tip[0] < -0.015 and abs(tip[1]) < 1e-6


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


@pytest.mark.parametrize("name", NEW_HANDS)
def test_a_pose_per_finger_sets_each_fingers_joints_from_its_own_flexion(name):
    """Hand.pose with {finger: flexion}: each finger's joints as the whole hand free-closed to that flexion,
    the opposition's as given; the same flexion for all is the scalar pose."""
    hand = hands.hand(name)
    opposition = hand.opposition.range_rad[1]
    flexions = {f.name: 0.1 * (k + 1) for k, f in enumerate(hand.fingers)}
    mixed = hand.pose(flexions, opposition)
    for k, finger in enumerate(hand.fingers):
        alone = hand.pose(flexions[finger.name], opposition)
        for joint, _ in finger.pose:
            assert mixed[joint] == pytest.approx(alone[joint]), (finger.name, joint)
    assert hand.pose({f.name: 0.7 for f in hand.fingers}, opposition) == hand.pose(0.7, opposition)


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
def _grasp(hand_name, objects, flex=1.3, opposition=None, depth_mm=30.0, stopped=(), squeezed=False):
    """A grasp record of any hand: every finger free-closed to `flex` (or {finger: flexion}), the opposition
    at `opposition` (its range's start by default), objects as {part: force_n} each, `stopped` fingers'
    targets ahead; `squeezed`: the objects press on each other, one group."""
    hand = hands.hand(hand_name)
    pose = hand.pose(flex, hand.opposition.range_rad[0] if opposition is None else opposition)
    flex = {f.name: flex.get(f.name, 0.0) if isinstance(flex, dict) else flex for f in hand.fingers}
    joints = np.array([pose.get(j, 0.0) for j in hand.joints])
    n, parts = len(objects), hand.part_names
    force = np.zeros((n, len(parts)), np.float32)
    for i, obj in enumerate(objects):
        for part, f in obj.items():
            force[i, parts.index(part)] = f
    palm_pose = np.zeros((n, 7))
    palm_pose[:, 2], palm_pose[:, 3] = hand.palm_face_m + depth_mm / 1000, 1.0
    target = np.array([flex[f.name] + (0.3 if f.name in stopped else 0.0) for f in hand.fingers])
    together = ~np.eye(n, dtype=bool) if squeezed else np.zeros((n, n), bool)
    return dict(held_mask=np.ones(n, bool), held_contacts=together, contact_parts=force > 0,
                joint_angles=joints, finger_target_final=target, hand_force_n=force,
                object_force_n=np.where(together, PRESS, 0.0).astype(np.float32), held_pose_palm=palm_pose,
                hand=hand_name)


def _label(fields, t: Thresholds | None = None) -> str:
    """The rules' label, with the hand's own thresholds (hand_thresholds) unless `t`."""
    hand = fields.pop("hand")
    return label_name(grasp_types(read_grasp(**fields, t=t, hand=hand)))


def _shadow_grasp(objects, **kwargs):
    return _grasp("shadow", objects, **kwargs)


PRESS = 4.0


OPPOSED = dict(flex=0.2, opposition=2.094)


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
    # the thumb's base turned under the fingers (THJ4 at +1.047), every finger little flexed: the thumb's pad
    # faces the fingers' pads (145 deg apart)
    assert _label(_shadow_grasp(objects, **OPPOSED)) == expected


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
    them, the palm free: a cup, at 1.3 rad as at 1.5 (the thumb curled beside them faces no rail)."""
    objects = [{f"{f}_distal": REST for f in FIVE[:2]}, {f"{f}_distal": REST for f in FIVE[2:4]}]
    assert _label(_shadow_grasp(objects, flex=1.5, depth_mm=60.0)) == "cup"
    assert _label(_shadow_grasp(objects, flex=1.3, depth_mm=60.0)) == "cup"


def test_shadow_objects_resting_near_the_palm_are_a_funnel():
    """At the palm, among the proximal links (5 mm below its face)."""
    objects = [{"ff_proximal": REST, "palm": REST}, {"mf_proximal": REST}, {"th_proximal": REST}]
    assert _label(_shadow_grasp(objects, flex=1.0, depth_mm=5.0)) == "funnel"


def test_shadow_objects_resting_in_its_hooked_fingers_are_a_cup_by_its_own_thresholds():
    """Objects resting on the five fingers curled far, 20 mm below the palm, the palm free: on the Shadow hand's
    short fingers that is the floor of the hook, a cup, as its labellers read it (its own funnel depth,
    mogx.analysis.types.HAND_THRESHOLDS); the Barrett's 38 mm, among its long proximal links, reads a funnel."""
    objects = [{f"{f}_distal": REST for f in FIVE[:2]}, {f"{f}_distal": REST for f in FIVE[2:4]}]
    assert _label(_shadow_grasp(objects, flex=1.5, depth_mm=20.0)) == "cup"
    assert _label(_shadow_grasp(objects, flex=1.5, depth_mm=20.0), t=Thresholds()) == "funnel"
    assert hand_thresholds("shadow").funnel_depth_m < Thresholds().funnel_depth_m == hand_thresholds("barrett").funnel_depth_m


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


def test_robotiq_shape_types_built_from_the_papers_words():
    """The whole-hand types on the gripper, each from its words: a wrap stopped round the objects with
    B and C turned together (loosely adducted); a cup on the three curled far; tracks on B and C side by side
    with A straight opposite as the wall; max on the palm with the scissor spread wide and the fingers little
    flexed (A's pad facing B's and C's); an inverse basket of three squeezed on the palm, the scissor parallel."""
    P = robotiq3f.SCISSOR_PARALLEL_RAD
    lo, hi = robotiq3f.SCISSOR_RANGE_RAD
    wrap = [{"palm": PRESS, "a_proximal": PRESS, "b_proximal": PRESS}, {"palm": REST, "c_proximal": PRESS}]
    assert _label(_grasp("robotiq3f", wrap, flex=0.6, opposition=lo, stopped=("a", "b", "c"))) == "cylindrical"
    on_the_curl = [{"a_distal": REST, "b_distal": REST}, {"c_distal": REST}]
    assert _label(_grasp("robotiq3f", on_the_curl, flex=1.8, opposition=P, depth_mm=60.0)) == "cup"
    rails = {"b": 0.4, "c": 0.4, "a": 0.0}
    assert _label(_grasp("robotiq3f", [{"b_distal": REST, "c_distal": REST}], flex=rails, opposition=0.2,
                         depth_mm=60.0)) == "tracks"
    on_the_palm = [{"palm": PRESS, "a_proximal": PRESS}, {"palm": PRESS, "b_proximal": PRESS, "c_proximal": PRESS}]
    assert _label(_grasp("robotiq3f", on_the_palm, flex=0.2, opposition=hi, squeezed=True)) == "max"
    assert _label(_grasp("robotiq3f", on_the_palm + [{"palm": PRESS}], flex=0.2, opposition=P,
                         squeezed=True)) == "inverse_basket"


def test_robotiq_objects_resting_near_the_palm_are_a_funnel():
    """Objects resting on the three proximal phalanges by the palm, the fingers half closed: a funnel."""
    objects = [{"a_proximal": REST, "palm": REST}, {"b_proximal": REST}, {"c_proximal": REST}]
    assert _label(_grasp("robotiq3f", objects, flex=0.6, opposition=robotiq3f.SCISSOR_PARALLEL_RAD,
                         depth_mm=25.0)) == "funnel"


def test_two_tripods_are_multiple_tripods_a_combination_the_barrett_lacks():
    objects = [{"th_tip": PRESS, "ff_tip": PRESS, "mf_tip": PRESS}, {"th_tip": PRESS, "rf_tip": PRESS, "lf_tip": PRESS}]
    assert _label(_shadow_grasp(objects, **OPPOSED)) == "multiple multi_finger_pinch"


def test_an_unopposed_thumb_pinches_nothing():
    """The thumb flat beside the index (little flexion): its pad does not face the fingers' pads; nor does
    it when the fingers curl far while the thumb turned under them stays straight (the fist's knuckles)."""
    assert "pinch" not in _label(_shadow_grasp([{"th_tip": PRESS, "ff_tip": PRESS}], flex=0.3))
    curled = {**{f: 1.3 for f in FIVE[:4]}, "th": 0.2}
    assert "pinch" not in _label(_shadow_grasp([{"th_tip": PRESS, "ff_tip": PRESS}], flex=curled, opposition=2.094))


# The two Barrett-N/A shape types, on the hand the paper predicts forms them
ALL_FIVE_ON_THE_OBJECTS = [{"palm": PRESS, "ff_proximal": PRESS, "mf_proximal": PRESS},
                           {"palm": PRESS, "rf_proximal": PRESS, "lf_proximal": PRESS, "th_middle": PRESS}]


def test_a_shadow_hand_fully_abducted_and_little_flexed_holding_on_its_palm_is_max():
    """Max: "fully abducted", "small flexion", the thumb opposed, palm and every finger on the objects: the
    thumb's base turned as far as it goes under the fingers (its pad facing theirs), all five little bent."""
    assert _label(_shadow_grasp(ALL_FIVE_ON_THE_OBJECTS, **OPPOSED)) == "max"
    # bent further, the thumb's pad no longer faces the fingers' (87 deg at flexion 0.5): no max
    assert _label(_shadow_grasp(ALL_FIVE_ON_THE_OBJECTS, flex=0.5, opposition=2.094)) != "max"


def test_a_shadow_hand_partly_abducted_squeezing_three_on_its_palm_is_an_inverse_basket():
    """Inverse basket: the thumb opposed, partially abducted, small flexion, palm and every finger on a
    larger volume (three or more) squeezed together."""
    objects = ALL_FIVE_ON_THE_OBJECTS + [{"palm": PRESS}]
    assert _label(_shadow_grasp(objects, flex=0.2, opposition=1.5, squeezed=True)) == "inverse_basket"
    # the same objects resting side by side, not squeezed: not a basket
    assert _label(_shadow_grasp(objects, flex=0.2, opposition=1.5)) != "inverse_basket"


def test_shadow_objects_on_two_curling_fingers_walled_by_the_thumb_are_tracks():
    """Tracks: objects on two fingers closing the same way, deep on their links, the palm free, the thumb
    opposite as the wall at the tracks' end (its base turned under, straight: its pad faces theirs)."""
    flex = {**{f: 0.6 for f in FIVE[:4]}, "th": 0.0}
    assert _label(_shadow_grasp([{"ff_distal": REST, "mf_distal": REST}], flex=flex, opposition=1.5,
                                depth_mm=60.0)) == "tracks"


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


def test_mjx_refuses_a_scene_whose_mesh_hull_it_would_read_as_nan():
    """The Robotiq palm's convex hull has degenerate faces whose normals MJX-JAX computes as NaN (its grasps
    then diverge): the mjx backend refuses the scene up front, naming the mesh and the backend that runs it."""
    scene = SceneConfig("sphere", "large", n_objects=4, hand="robotiq3f")
    engine = GraspEngine(scene, GraspConfig(**SHORT), backend="mjx", batch_size=1)
    with pytest.raises(ValueError, match="rq_palm.*backend native"):
        engine.physics()
