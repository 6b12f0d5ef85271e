"""The type rules against the paper's words: hand-built grasp records, one per type and a near miss each,
the four types the paper marks N/A on the Barrett, and the combinations the paper lists for the Barrett.

A grasp here is written as the paper describes it: the spread, each finger's proximal flexion, and per
object the hand parts it meets with a force and where it lies. Forces are either a finger's motor squeezing
(PRESS_N, a few newtons) or an object resting under its own weight (REST_N, a 32 mm sphere's 0.15 N), far
from any threshold; flexion is "small" (a few degrees past the 69 deg preshape: the distal link at its
rest points down and out, 122 deg from the palm's plane) or "large" (near the 140 deg stop: the distal link
lies under the objects, 172 deg); an object lies "near the palm" (NEAR_MM, a funnel's wide end) or "out on
the curl" (CURL_MM, on the distal links, which stand 56-70 mm below the proximal axes).
"""

import numpy as np
import pytest

from mogx.analysis.types import (PAPER_BARRETT_NA, PAPER_BARRETT_TYPES, TYPES, Thresholds, explain, grasp_types,
                                 label_name, one_short, read_grasp)
from mogx.models.hands.barrett import barrett_constants as bh
from mogx.models.hands.barrett import BARRETT, closing_directions_rad
from mogx.rollout import record as schema

PART_NAMES = BARRETT.part_names
PALM_FACE_M = BARRETT.palm_face_m
SPREAD = schema.index("joint_angles", bh.SPREAD_JOINTS[0])
PROXIMAL = schema.index("joint_angles", *bh.PROXIMAL_JOINTS)


def label_grasp(t: Thresholds = Thresholds(), **fields) -> np.ndarray:
    """Type counts of one grasp from its record fields."""
    return grasp_types(read_grasp(**fields, t=t), t)


PRESS_N = 4.0  # a finger driven against an object by its motor
REST_N = 0.15  # an object resting on a part: its weight
SMALL_DEG, LARGE_DEG = 80.0, 130.0  # proximal flexion: a little past the 69 deg preshape, near the 140 deg stop
TRACKS_DEG = [LARGE_DEG, LARGE_DEG, SMALL_DEG]  # F1, F2 curled into rails, F3 a wall at the tracks' end
NEAR_MM, CURL_MM = 30.0, 65.0  # an object's centre below the palm's face: among the proximal links, on the distal


def record(spread_deg, flex_deg, objects, together=(), stopped=(), depth_mm=NEAR_MM):
    """Record fields of a grasp: objects are {part: force_n} (parts as in PART_NAMES), together
    (i, j, force_n) object pairs in contact, stopped the fingers whose motor ran ahead of the link,
    depth_mm each object's centre below the palm's face (one for all, or one each)."""
    n = len(objects)
    pose = np.zeros((n, 7))
    pose[:, 2] = PALM_FACE_M + np.broadcast_to(depth_mm, n) / 1000.0
    pose[:, 3] = 1.0
    joints = np.zeros(len(bh.HAND_JOINTS))
    joints[SPREAD] = np.deg2rad(spread_deg)
    joints[PROXIMAL] = np.deg2rad(np.broadcast_to(flex_deg, 3))
    target = joints[PROXIMAL] + np.array([0.3 if k in stopped else 0.0 for k in bh.FINGERS])
    force = np.zeros((n, len(PART_NAMES)), np.float32)
    touched = np.zeros((n, len(PART_NAMES)), bool)
    for i, parts in enumerate(objects):
        for part, f in parts.items():
            force[i, PART_NAMES.index(part)] = f
            touched[i, PART_NAMES.index(part)] = True
    contacts, object_force = np.zeros((n, n), bool), np.zeros((n, n), np.float32)
    for i, j, f in together:
        contacts[i, j] = contacts[j, i] = True
        object_force[i, j] = object_force[j, i] = f
    return dict(held_mask=np.ones(n, bool), held_contacts=contacts, contact_parts=touched, joint_angles=joints,
                finger_target_final=target, hand_force_n=force, object_force_n=object_force, held_pose_palm=pose)


def label(r) -> str:
    return label_name(label_grasp(**r))


def types_of(r) -> set:
    return {t.removeprefix("multiple ") for t in label(r).split(" & ")}


# --- each type from the paper's words, and a near miss that the words make another type -------------------
GRASPS = {
    # "The fingers and thumb form a cylindrical shape": adducted, all three wrap with resistance, palm
    "cylindrical": (record(0, LARGE_DEG, [{"palm": PRESS_N, "f1_proximal": PRESS_N}, {"f2_proximal": PRESS_N, "palm": REST_N},
                                          {"f3_distal": PRESS_N, "palm": PRESS_N}],
                           together=[(0, 1, PRESS_N), (1, 2, PRESS_N)], stopped=(1, 2, 3)), "cylindrical"),
    # "The fingers form a funnel shape, and the fingertips form and control the funnel's opening": the Y
    # spread, the fingers converging round objects that rest in its wide end, near the palm
    "funnel": (record(60, LARGE_DEG, [{"f1_proximal": REST_N}, {"f2_proximal": REST_N}, {"f3_proximal": REST_N}],
                      together=[(0, 1, REST_N), (1, 2, REST_N)]), "funnel"),
    # "All fingers are bending upward to form a space": each object rests in the curl of one finger
    "cup": (record(0, LARGE_DEG, [{"f1_proximal": REST_N, "f1_distal": REST_N}, {"f3_proximal": REST_N}],
                   depth_mm=CURL_MM), "cup"),
    # "Two fingers form two tracks so that the objects stay on the tracks, while a third finger may also be applied
    # to block the end": F1, F2 side by side, curled under an object that lies across both, F3 a wall facing them
    "tracks": (record(0, TRACKS_DEG, [{"f1_distal": REST_N, "f2_distal": REST_N}], depth_mm=CURL_MM), "tracks"),
    # "Fingers form a shape like a wire basket ... The objects are squeezed together"
    "inverse_basket": (record(60, SMALL_DEG, [{"palm": REST_N, "f1_distal": PRESS_N}, {"f2_distal": PRESS_N},
                                              {"f3_distal": PRESS_N, "palm": REST_N}],
                              together=[(0, 1, PRESS_N), (1, 2, PRESS_N), (0, 2, PRESS_N)]), "inverse_basket"),
    # "Objects are grasped in between the sides of two fingers"
    "abduction_clip": (record(10, SMALL_DEG, [{"f1_side": PRESS_N, "f2_side": PRESS_N}]), "abduction_clip"),
    # "A finger presses the objects against the palm"
    "finger_palm_clip": (record(0, [SMALL_DEG, SMALL_DEG, LARGE_DEG], [{"palm": PRESS_N, "f3_proximal": PRESS_N}],
                                stopped=(3,)), "finger_palm_clip"),
    # "Two fingers ... press against each other ... the palmar side of the fingers"
    "finger_finger_clip": (record(0, LARGE_DEG, [{"f1_proximal": PRESS_N, "f3_distal": PRESS_N}]), "finger_finger_clip"),
    # "Two fingertips use their tips pressing on the objects"
    "fingertip_fingertip_pinch": (record(0, LARGE_DEG, [{"f1_tip": PRESS_N}, {"f3_tip": PRESS_N}],
                                         together=[(0, 1, PRESS_N)]), "fingertip_fingertip_pinch"),
    # "A fingertip uses its tip to press the objects on another finger"
    "fingertip_finger_pinch": (record(0, LARGE_DEG, [{"f3_tip": PRESS_N, "f1_distal": PRESS_N}]), "fingertip_finger_pinch"),
    # "Multiple fingertips use their tips pressing on the objects ... tripod support"
    "multi_finger_pinch": (record(60, LARGE_DEG, [{"f1_tip": PRESS_N, "f2_tip": PRESS_N}, {"f3_tip": PRESS_N}],
                                  together=[(0, 1, PRESS_N)]), "multi_finger_pinch"),
}

NEAR_MISSES = {
    # the wrap spread to a T (not adducted): F3 alone presses an object on the palm, another rests on F1
    "cylindrical": (record(90, LARGE_DEG, [{"palm": PRESS_N, "f3_proximal": PRESS_N}, {"f1_tip": REST_N}],
                           depth_mm=[NEAR_MM, CURL_MM]), "cup & finger_palm_clip"),
    # the same objects apart, each out on its own curled finger, far from the palm: a cup
    "funnel": (record(60, LARGE_DEG, [{"f1_tip": REST_N}, {"f2_tip": REST_N}, {"f3_tip": REST_N}], depth_mm=CURL_MM),
               "cup"),
    # two opposed curled fingers pressing one object between them: a finger-finger clip, not a cup
    "cup": (record(0, LARGE_DEG, [{"f1_proximal": PRESS_N, "f3_proximal": PRESS_N}]), "finger_finger_clip"),
    # the object lies on F1 and F3, which close towards each other: not rails but a cup's floor
    "tracks": (record(0, LARGE_DEG, [{"f1_distal": REST_N, "f3_distal": REST_N}], depth_mm=CURL_MM), "cup"),
    # the basket without the palm, its objects resting among the converging fingers: a funnel
    "inverse_basket": (record(60, SMALL_DEG, [{"f1_proximal": REST_N}, {"f2_proximal": REST_N}, {"f3_proximal": REST_N}],
                              together=[(0, 1, REST_N), (1, 2, REST_N)]), "funnel"),
    # the sides only graze the object, which lies on the rails F1 and F2
    "abduction_clip": (record(10, TRACKS_DEG, [{"f1_side": REST_N, "f2_side": REST_N, "f1_distal": REST_N,
                                               "f2_distal": REST_N}], depth_mm=CURL_MM), "tracks"),
    # no palm: F3's tip presses the object on F1
    "finger_palm_clip": (record(0, LARGE_DEG, [{"f3_tip": PRESS_N, "f1_proximal": PRESS_N}]), "fingertip_finger_pinch"),
    # the tips instead of the link faces
    "finger_finger_clip": (record(0, LARGE_DEG, [{"f1_tip": PRESS_N, "f3_tip": PRESS_N}]), "fingertip_fingertip_pinch"),
    # a third tip joins: a tripod
    "fingertip_fingertip_pinch": (record(60, LARGE_DEG, [{"f1_tip": PRESS_N, "f2_tip": PRESS_N}, {"f3_tip": PRESS_N}],
                                         together=[(0, 1, PRESS_N)]), "multi_finger_pinch"),
    # F3 presses with its link face, not its tip
    "fingertip_finger_pinch": (record(0, LARGE_DEG, [{"f3_proximal": PRESS_N, "f1_distal": PRESS_N}]),
                               "finger_finger_clip"),
    # two tips only
    "multi_finger_pinch": (record(0, LARGE_DEG, [{"f1_tip": PRESS_N}, {"f3_tip": PRESS_N}], together=[(0, 1, PRESS_N)]),
                           "fingertip_fingertip_pinch"),
}


@pytest.mark.parametrize("name", sorted(GRASPS))
def test_the_papers_words_make_each_type(name):
    r, expected = GRASPS[name]
    assert label(r) == expected, explain(read_grasp(**r))


@pytest.mark.parametrize("name", sorted(NEAR_MISSES))
def test_a_near_miss_is_another_type(name):
    r, expected = NEAR_MISSES[name]
    assert name not in types_of(r) and label(r) == expected, explain(read_grasp(**r))


def test_every_type_has_a_grasp_and_a_near_miss():
    assert set(GRASPS) | {"max"} == set(TYPES) and set(NEAR_MISSES) | {"max"} == set(TYPES)


def test_touching_without_force_is_no_clip_or_pinch():
    """"press", "clip", "pinch": two objects lying in separate fingers and touching each other are no clip."""
    resting = record(0, LARGE_DEG, [{"f1_proximal": REST_N}, {"f3_proximal": REST_N}], together=[(0, 1, REST_N)])
    assert label(resting) == "funnel"  # contained between opposed fingers, not clipped
    pressed = record(0, LARGE_DEG, [{"f1_proximal": PRESS_N}, {"f3_proximal": PRESS_N}], together=[(0, 1, PRESS_N)])
    assert label(pressed) == "finger_finger_clip"


def test_a_press_is_what_the_labellers_see_as_one_an_arrow_of_a_centimetre():
    """The labelling guide, which the reference labels follow: "a visible arrow of about 1 cm or more is a press,
    a dot without an arrow a touch or a rest", the arrows drawn 1 cm a newton. Tips touching two objects at
    0.7 N (a 7 mm arrow, several objects' weight) leave them resting in the cup; at 2 N they pinch them."""
    def tips(force_n):
        return record(0, LARGE_DEG, [{"f1_tip": force_n}, {"f3_tip": force_n}], together=[(0, 1, force_n)],
                      depth_mm=CURL_MM)
    assert label(tips(0.7)) == "cup"
    assert label(tips(2.0)) == "fingertip_fingertip_pinch"


def test_schema_1_records_without_forces_read_touches_as_presses():
    r = GRASPS["finger_finger_clip"][0]
    old = {k: v for k, v in r.items() if k not in ("hand_force_n", "object_force_n")}
    g = read_grasp(**old)
    assert not g.forces and label(old) == "finger_finger_clip" and "no forces (schema 1)" in explain(g)


def test_explain_names_each_condition_and_the_closest_type_of_an_unlabelled_grasp():
    # an object out on F1's curl and touching the palm, not pressed: no clip (no force), no cup (the palm),
    # no funnel (not near the palm)
    r = record(90, LARGE_DEG, [{"palm": REST_N, "f1_proximal": REST_N}], depth_mm=CURL_MM)
    text = explain(read_grasp(**r))
    assert label(r) == "unlabelled" and "closest: Cup, failed: finger contact only (no palm)" in text
    assert "[ ] the palm presses it" in text and "[x] large flexion" in text


def test_one_short_names_the_single_condition_a_grasp_misses_of_each_type_it_is_not():
    # the paper's cylindrical wrap with the objects held a few mm off the palm (resting in the wrap, not
    # pressed on the palm): a funnel, one condition short of cylindrical (the palm contact), and not of the
    # finger-palm clip, which misses both the palm and its one finger
    wrap = record(0, LARGE_DEG, [{"f1_proximal": PRESS_N}, {"f2_proximal": PRESS_N}, {"f3_distal": PRESS_N}],
                  together=[(0, 1, REST_N), (1, 2, REST_N)], stopped=(1, 2, 3))
    short = one_short(read_grasp(**wrap))
    assert label(wrap) == "funnel"
    assert short["cylindrical"] == "palm contact"
    assert "funnel" not in short and "finger_palm_clip" not in short
    # rails whose third finger curls under the objects as well: a cup, one short of tracks (the wall)
    curled = record(0, LARGE_DEG, [{"f1_distal": REST_N, "f2_distal": REST_N}], depth_mm=CURL_MM)
    assert label(curled) == "cup"
    assert one_short(read_grasp(**curled))["tracks"].startswith("a third finger faces the tracks as a wall")
    # objects resting on the fingers, nothing pressing them: not near any clip or pinch, whose exclusions
    # ("only the sides", "no palm") hold whenever nothing presses, but whose defining press is missing
    resting = record(0, LARGE_DEG, [{"f1_proximal": REST_N}, {"f3_proximal": REST_N}], together=[(0, 1, REST_N)])
    near = one_short(read_grasp(**resting))
    assert not {"abduction_clip", "finger_palm_clip", "finger_finger_clip", "fingertip_fingertip_pinch",
                "fingertip_finger_pinch", "multi_finger_pinch"} & set(near), near


# --- the four types the paper marks N/A on the Barrett ------------------------------------------------------
def test_the_papers_barrett_column():
    """Table "Grasp types", row "Barrett hand examples": N/A under Inverse basket, Max, Finger-finger clip
    and Multi-finger pinch."""
    assert PAPER_BARRETT_NA == {"inverse_basket", "max", "finger_finger_clip", "multi_finger_pinch"}
    assert len(PAPER_BARRETT_TYPES) == 8


def test_max_cannot_form_on_the_barrett():
    """Max needs the thumb opposed ("Yes") with the fingers fully abducted: on the Barrett, spreading F1 and F2
    towards 180 deg turns them to F3's side, so no two fingers close towards each other."""
    t = Thresholds()
    for spread in np.linspace(*bh.SPREAD_RANGE_RAD, 721):
        d = closing_directions_rad(spread)
        angle = lambda a, b: min(abs(d[a] - d[b]) % (2 * np.pi), 2 * np.pi - abs(d[a] - d[b]) % (2 * np.pi))
        opposed = any(angle(a, b) >= t.opposed_from_rad for a, b in ((0, 1), (0, 2), (1, 2)))
        assert not (opposed and spread >= t.fully_abducted_from_rad)
    wide = record(170, SMALL_DEG, [{"palm": PRESS_N, "f1_distal": PRESS_N}, {"f2_distal": PRESS_N, "f3_distal": PRESS_N}],
                  together=[(0, 1, PRESS_N)])
    assert "max" not in types_of(wide)


def test_a_tripod_needs_three_tips_with_an_opposed_pair():
    """Multi-finger pinch: three tips pressing one group, the thumb opposed ("Yes"). With F1 and F2 spread to
    F3's side (180 deg) no tip opposes another, so the same three tips are no tripod; and once a link face
    presses too (the Barrett's coupled links curl in behind the tips), it is no pinch by the tips."""
    tips = [{"f1_tip": PRESS_N, "f2_tip": PRESS_N}, {"f3_tip": PRESS_N}]
    assert label(record(60, LARGE_DEG, tips, together=[(0, 1, PRESS_N)])) == "multi_finger_pinch"
    assert "multi_finger_pinch" not in types_of(record(180, LARGE_DEG, tips, together=[(0, 1, PRESS_N)]))
    behind = [{"f1_tip": PRESS_N, "f2_tip": PRESS_N, "f2_distal": PRESS_N}, {"f3_tip": PRESS_N}]
    assert "multi_finger_pinch" not in types_of(record(60, LARGE_DEG, behind, together=[(0, 1, PRESS_N)]))


def test_a_finger_finger_clip_needs_two_link_faces_pressing_with_neither_tip():
    """Finger-finger clip: palmar link faces of two opposed fingers press the objects. The Barrett's coupled
    distal link curls its tip in ahead of the link face, so a tip meets the object first: a fingertip pinch."""
    with_tip = record(0, LARGE_DEG, [{"f1_proximal": PRESS_N, "f1_tip": PRESS_N, "f3_distal": PRESS_N}])
    assert label(with_tip) == "fingertip_finger_pinch"


def test_an_inverse_basket_needs_the_palm_reached_with_little_flexion():
    """Inverse basket: small flexion, palm contact, objects squeezed together. With the fingers only a little
    past the preshape the objects must reach up to the palm between barely closed fingers; once the fingers
    close enough to squeeze them, the flexion is large and it is a cylindrical wrap."""
    squeezed = [{"palm": REST_N, "f1_distal": PRESS_N}, {"f2_distal": PRESS_N}, {"f3_distal": PRESS_N, "palm": REST_N}]
    pairs = [(0, 1, PRESS_N), (1, 2, PRESS_N), (0, 2, PRESS_N)]
    assert "inverse_basket" in types_of(record(60, SMALL_DEG, squeezed, pairs))
    assert "inverse_basket" not in types_of(record(60, LARGE_DEG, squeezed, pairs))


# --- the combinations the paper lists with a Barrett example (Table "Multiple and hybrid types") ------------
SCISSORS = {"f1_side": PRESS_N, "f2_side": PRESS_N}
COMBINATIONS = {
    "multiple abduction_clip": record(0, SMALL_DEG, [SCISSORS, dict(SCISSORS)]),
    "multiple finger_palm_clip": record(90, LARGE_DEG, [{"palm": PRESS_N, "f1_proximal": PRESS_N},
                                                        {"palm": PRESS_N, "f2_proximal": PRESS_N}]),
    "multiple fingertip_fingertip_pinch": record(90, LARGE_DEG, [{"f1_tip": PRESS_N, "f2_tip": PRESS_N},
                                                                 {"f1_tip": PRESS_N, "f2_tip": PRESS_N}]),
    "multiple fingertip_finger_pinch": record(0, LARGE_DEG, [{"f3_tip": PRESS_N, "f1_distal": PRESS_N},
                                                             {"f1_tip": PRESS_N, "f3_distal": PRESS_N}]),
    "cylindrical & fingertip_fingertip_pinch": record(
        0, LARGE_DEG, [{"palm": PRESS_N, "f1_proximal": PRESS_N}, {"f2_proximal": PRESS_N, "f3_proximal": PRESS_N},
                       {"f1_tip": PRESS_N, "f3_tip": PRESS_N}], together=[(0, 1, PRESS_N)], stopped=(1, 2, 3)),
    "cylindrical & abduction_clip": record(
        0, LARGE_DEG, [{"palm": PRESS_N, "f1_proximal": PRESS_N}, {"f2_proximal": PRESS_N, "f3_proximal": PRESS_N},
                       SCISSORS], together=[(0, 1, PRESS_N)], stopped=(1, 2, 3)),
    "funnel & abduction_clip": record(50, LARGE_DEG, [{"f1_proximal": REST_N}, {"f2_proximal": REST_N},
                                                      {"f3_proximal": REST_N}, SCISSORS],
                                      together=[(0, 1, REST_N), (1, 2, REST_N)]),
    "funnel & fingertip_fingertip_pinch": record(
        60, SMALL_DEG, [{"f1_tip": REST_N}, {"f2_tip": REST_N, "f3_distal": REST_N}, {"f1_tip": PRESS_N, "f3_tip": PRESS_N}],
        together=[(0, 1, REST_N)]),
    "cup & finger_palm_clip": record(0, LARGE_DEG, [{"f1_proximal": REST_N}, {"f2_distal": REST_N},
                                                    {"palm": PRESS_N, "f3_proximal": PRESS_N}],
                                     depth_mm=[CURL_MM, CURL_MM, NEAR_MM]),
    "tracks & finger_palm_clip": record(0, TRACKS_DEG, [{"f1_distal": REST_N, "f2_distal": REST_N},
                                                       {"palm": PRESS_N, "f3_proximal": PRESS_N}],
                                        depth_mm=[CURL_MM, NEAR_MM], stopped=(3,)),
}


@pytest.mark.parametrize("expected", sorted(COMBINATIONS))
def test_the_papers_barrett_combinations(expected):
    r = COMBINATIONS[expected]
    assert label(r) == expected, explain(read_grasp(**r))


# --- the reference set labelled by eye (tests/data/reference_labels.json) ----------------------------------
def test_the_reference_set_is_well_formed():
    from pathlib import Path

    from mogx.analysis import reference

    data = Path(__file__).parent / "data"
    sets = ("", "_s11", "_s11b", "_s11c", "_s11d", "_s12", "_s12b", "_s12c", "_s12d")
    ref = reference.load(*(data / f"reference_labels{s}.json" for s in sets))
    grasps = ref["grasps"]
    # no grasp id twice: each set was drawn leaving out the ids of the sets before it
    assert len(grasps) == 300 and len({g["grasp_id"] for g in grasps}) == 300
    held_out = reference.load(*(data / f"reference_labels{s}.json" for s in sets[5:]))["grasps"]
    assert {g["grasp_id"] for g in grasps if g["split"] == "held_out"} == {g["grasp_id"] for g in held_out}
    assert all(g["label"] and g["note"] and g["dataset"] in ref["datasets"] for g in grasps)
    assert all(len(g["guided_labels"]) == 2 for g in grasps)  # three labellers on every set
    assert all(source["command"].startswith("python -m mogx.collect") for source in ref["datasets"].values())


def test_agreement_counts_exact_labels_and_names_the_confusions():
    from mogx.analysis.reference import agreement

    # grasp 1 of data set "e" is another grasp than grasp 1 of "d" (an id is one grasp within one data set)
    ref = {"grasps": [{"dataset": "d", "grasp_id": 1, "split": "held_out", "label": "cup"},
                      {"dataset": "d", "grasp_id": 2, "split": "held_out", "label": "funnel & abduction_clip"},
                      {"dataset": "e", "grasp_id": 1, "split": "tune", "label": "tracks"}]}
    rules = {("d", 1): "cup", ("d", 2): "cup & abduction_clip", ("e", 1): "unlabelled"}
    result = agreement(ref, rules)
    assert result["held_out"]["agree"] == 1 and result["held_out"]["confusions"] == {"funnel -> cup": 1}
    assert result["tune"]["confusions"] == {"tracks -> unlabelled": 1}
    assert "labellers_agree" not in result["held_out"]
    ref["grasps"][0]["second_label"], ref["grasps"][1]["second_label"] = "cup", "cup & abduction_clip"
    result = agreement(ref, rules)["held_out"]
    assert result["labellers_agree"] == 1 and result["second_agrees_with_rules"] == 2
    # three labellers: the consensus is the label two of them gave; three different labels give none
    ref["grasps"][0]["guided_labels"] = [{"label": "funnel"}, {"label": "funnel"}]  # the first said cup
    ref["grasps"][1]["guided_labels"] = [{"label": "cup"}, {"label": "tracks"}]  # funnel & abduction_clip first
    result = agreement(ref, rules)["held_out"]["consensus"]
    assert result["of"] == 2 and result["grasps"] == 1 and result["agree"] == 0
    assert result["confusions"] == {"funnel -> cup": 1}
    assert result["labellers_pairwise"] == {"0-1": 0, "0-2": 0, "1-2": 1}


def test_fleiss_kappa_matches_the_textbook_example():
    """Fleiss' kappa's worked example (Wikipedia, "Fleiss' kappa": 10 subjects, 14 raters, 5 categories):
    P-bar 0.378, P-bar-e 0.213, kappa 0.210."""
    from mogx.analysis.reference import fleiss_kappa

    table = [[0, 0, 0, 0, 14], [0, 2, 6, 4, 2], [0, 0, 3, 5, 6], [0, 3, 9, 2, 0], [2, 2, 8, 1, 1],
             [7, 7, 0, 0, 0], [3, 2, 6, 3, 0], [2, 5, 3, 2, 2], [6, 5, 2, 1, 0], [0, 2, 2, 3, 7]]
    labels = [[c for c, n in zip("abcde", row) for _ in range(n)] for row in table]
    assert fleiss_kappa(labels) == pytest.approx(0.210, abs=1e-3)
    assert fleiss_kappa([["cup"] * 3, ["funnel"] * 3]) == 1.0
    with pytest.raises(ValueError, match="as many for each"):
        fleiss_kappa([["cup", "cup"], ["cup"]])
    with pytest.raises(ValueError, match="as many for each"):
        fleiss_kappa([])


def test_agreement_over_the_grasps_every_labeller_labels_alike():
    from mogx.analysis.reference import agreement

    # four grasps, three labellers: all alike on grasps 1-3 (the rules miss grasp 3), split on grasp 4
    labels = {1: ["cup"] * 3, 2: ["funnel"] * 3, 3: ["cup"] * 3, 4: ["cup", "funnel", "funnel"]}
    ref = {"grasps": [{"dataset": "d", "grasp_id": i, "split": "held_out", "label": ls[0],
                       "guided_labels": [{"label": x} for x in ls[1:]]} for i, ls in labels.items()]}
    rules = {("d", 1): "cup", ("d", 2): "funnel", ("d", 3): "funnel", ("d", 4): "funnel"}
    result = agreement(ref, rules)["held_out"]["consensus"]
    assert result["unanimous"] == dict(grasps=3, agree=2, share=2 / 3, confusions={"cup -> funnel": 1})
    # the guided pair agree on all four; the first labeller with them on three (not grasp 4), the rules too
    # (not grasp 3)
    assert result["guided_pair"] == dict(grasps=4, first_agrees=3, rules_agree=3)
    kappa = result["kappa"]
    # the guided labellers give the same labels: Cohen's kappa 1. The rules (cup, funnel, funnel, funnel)
    # against a guided labeller (cup, funnel, cup, funnel): observed 3/4; chance 1/4 x 2/4 + 3/4 x 2/4 = 1/2;
    # kappa (3/4 - 1/2) / (1 - 1/2) = 0.5
    assert kappa["labellers_cohen"]["1-2"] == 1.0
    assert kappa["rules_cohen"]["1"] == pytest.approx(0.5)


def test_agree_measures_other_thresholds_and_refuses_unknown_ones(tmp_path):
    """`agree --threshold NAME=VALUE` relabels with another threshold (here a press threshold above the
    squeeze, so the pinch becomes the cup it rests in); a name or value it cannot read exits 2 naming the
    valid names."""
    import subprocess
    import sys
    from mogx.analysis.reference import thresholds

    assert thresholds(["press_n=5", "basket_min_objects=4"]) == Thresholds(press_n=5.0, basket_min_objects=4)
    tips = record(0, LARGE_DEG, [{"f1_tip": PRESS_N}, {"f3_tip": PRESS_N}], together=[(0, 1, PRESS_N)],
                  depth_mm=CURL_MM)
    assert label(tips) == "fingertip_fingertip_pinch"
    assert label_name(label_grasp(**tips, t=thresholds([f"press_n={2 * PRESS_N}"]))) == "cup"
    for bad, named in (("press=1", "press_n, opposed_from_rad"), ("press_n=much", "not a number"),
                       ("press_n=-1", "0 or more"), ("funnel_depth_m=nan", "0 or more")):
        run = subprocess.run([sys.executable, "-m", "mogx.analysis.reference", "agree", "x.json", "--threshold", bad],
                             capture_output=True, text=True, cwd=tmp_path)
        assert run.returncode == 2 and named in run.stderr, run.stderr


def test_a_cup_needs_all_fingers_bending_upward_not_only_the_one_holding_the_objects():
    """Cup: "All fingers are bending upward to form a space to hold the objects". Objects resting out on F3's
    curl while F1 and F2 curl as far beside it are a cup, though F3 itself stops short of the other two; the
    same objects on F3 curled far while F1 and F2 stay near the preshape are not: not all fingers bend up."""
    on_f3 = [{"f3_proximal": REST_N, "f3_distal": REST_N}, {"f3_distal": REST_N}]
    assert label(record(0, [LARGE_DEG, LARGE_DEG, LARGE_DEG - 30], on_f3, depth_mm=CURL_MM)) == "cup"
    assert "cup" not in types_of(record(0, [SMALL_DEG, SMALL_DEG, LARGE_DEG], on_f3, depth_mm=CURL_MM))


def test_rails_whose_third_finger_curls_under_the_objects_too_are_a_cup_not_tracks():
    """Tracks: "a third finger may also be applied to block the end of the tracks"; Cup: "All fingers are
    bending upward to form a space". The same object across F1 and F2's curled rails is tracks while F3 stands
    as a wall facing them, and a cup once F3 curls under the objects as well."""
    across = [{"f1_distal": REST_N, "f2_distal": REST_N}]
    assert label(record(0, TRACKS_DEG, across, depth_mm=CURL_MM)) == "tracks"
    assert label(record(0, LARGE_DEG, across, depth_mm=CURL_MM)) == "cup"


def test_fingers_curled_to_one_side_hold_a_funnel_or_a_cup_by_where_the_objects_lie_never_tracks():
    """Past 120 deg of spread no two Barrett fingers face each other: all three curl to one side. Funnel: "the
    fingertips form and control the funnel's opening"; Cup: "All fingers are bending upward to form a space".
    Spheres near the palm among the curled fingers are a funnel there as at the "Y" (three labellers read
    these as the funnel's V), the same spheres out on the distal links a cup; and never tracks, even across
    two side-by-side fingers: tracks need a third finger facing them, to "block the end of the tracks"."""
    spoon = [{"f1_distal": REST_N, "f3_distal": REST_N}, {"f2_distal": REST_N}]
    assert label(record(175, LARGE_DEG, spoon)) == "funnel"
    assert label(record(60, LARGE_DEG, spoon)) == "funnel"
    assert label(record(175, LARGE_DEG, spoon, depth_mm=CURL_MM)) == "cup"
    rails = [{"f1_distal": REST_N, "f2_distal": REST_N}]
    assert label(record(175, LARGE_DEG, rails, depth_mm=CURL_MM)) == "cup"


def test_one_hand_forms_one_shape_a_wrap_touching_the_palm_is_cylindrical_not_also_a_funnel():
    """The shape types "usually involve all fingers": one hand, one shape. Three fingers wrapped round
    objects that touch the palm, adducted and stopped by them, are the cylindrical shape ("finger and
    palm"), though the same objects near the palm between opposed fingers meet a funnel's conditions too."""
    wrap = record(0, LARGE_DEG, [{"palm": REST_N, "f1_proximal": PRESS_N}, {"f2_proximal": PRESS_N},
                                 {"f3_proximal": PRESS_N, "palm": REST_N}],
                  together=[(0, 1, REST_N), (1, 2, REST_N)], stopped=(1, 2, 3))
    assert label(wrap) == "cylindrical"
    assert "Funnel: FITS" in explain(read_grasp(**wrap))
