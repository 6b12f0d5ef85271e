"""The paper's 12 multi-object grasp types, labelled by rule (docs/types.md quotes each rule's source).

A grasp is read at one moment, after the hold (the grasp as lifted, what the paper's
authors looked at): `joint_angles_lifted`, `contact_parts` and the contact forces
`hand_force_n`, `object_force_n` (schema 2). It is read at two levels, as the paper does:
  - the whole hand for the shape-based types (their shapes "usually involve all fingers"),
  - each group of held objects (held objects joined by object-object contacts) for
    the function-based types, which "usually involve a subset of fingers".
Each type is a list of named conditions (`Condition`), so `explain` can print which
held and which failed. A grasp's labels are a multiset: two groups of one type make
"multiple <type>", several types a combination (the paper's "Combination of types").
A grasp no type fits is "unlabelled"; `closest` names the type with the fewest failed
conditions and what failed.
"""

import dataclasses
from typing import NamedTuple

import numpy as np

from mogx.analysis.features import HandView, part_touch, view
from mogx.models import hands

PALM = 0  # the palm's index in a hand's part_names
SHAPE_TYPES = ("cylindrical", "funnel", "cup", "tracks", "inverse_basket", "max")
FUNCTION_TYPES = ("abduction_clip", "finger_palm_clip", "finger_finger_clip", "fingertip_fingertip_pinch",
                  "fingertip_finger_pinch", "multi_finger_pinch")
TYPES = SHAPE_TYPES + FUNCTION_TYPES
PAPER_NAMES = {"cylindrical": "Cylindrical", "funnel": "Funnel", "cup": "Cup", "tracks": "Tracks",
               "inverse_basket": "Inverse basket", "max": "Max", "abduction_clip": "Abduction clip (scissors)",
               "finger_palm_clip": "Finger-palm clip", "finger_finger_clip": "Finger-finger clip",
               "fingertip_fingertip_pinch": "Fingertip-fingertip pinch",
               "fingertip_finger_pinch": "Fingertip-finger pinch", "multi_finger_pinch": "Multi-finger pinch (tripod)"}
# The paper's Table "Grasp types" (label table-types), row "Barrett hand examples": N/A under Inverse
# basket and Max (shape row) and under Finger-finger clip and Multi-finger pinch (function row)
PAPER_BARRETT_NA = frozenset({"inverse_basket", "max", "finger_finger_clip", "multi_finger_pinch"})
PAPER_BARRETT_TYPES = frozenset(TYPES) - PAPER_BARRETT_NA
UNLABELLED = "unlabelled"
LIFTED_JOINTS = "joint_angles_lifted"  # the joints read with the contacts and forces (after the hold)


@dataclasses.dataclass(frozen=True)
class Thresholds:
    """Every number behind the paper's words, with its reason (docs/types.md shows the measured
    distribution behind each)."""
    # "press", "clip", "pinch": a part presses an object when the normal force exceeds what resting
    # contacts carry. A 32 mm sphere weighs 0.10 N; resting contacts on one part measure below ~0.3 N,
    # a finger driven against an object by its motor gives 1-30 N (docs/types.md, histogram). 1 N, the
    # foot of the driven mode, is also what the labellers count as a press: the labelling guide's arrow
    # of a centimetre (tests/data/labelling_guide.md, 1 cm a newton); 0.5 N made presses of 5 mm arrows
    press_n: float = 1.0
    # two fingers close towards each other (an opposable thumb): closing directions at least 120 deg
    # apart, the angle of the Barrett's symmetric three-finger "Y" (spread 60 deg), where every pair opposes
    opposed_from_rad: float = np.deg2rad(120.0)
    # two fingers close the same way (the rails of tracks): closing directions within 60 deg,
    # the complement of "opposed" with a 60 deg band between for neither
    parallel_below_rad: float = np.deg2rad(60.0)
    # "loosely adducted" (cylindrical): F1 and F2 within 60 deg of each other (spread < 30 deg), so
    # they wrap the same side of the objects; "fully abducted": the spread within 30 deg of its 180 deg
    # stop ("spread as wide as possible"). Between: "partially abducted". On the Barrett F1 and F2 stand
    # 2 AW - 2 half widths = 25 mm apart at spread 0, so a gap between them exists at every spread.
    # Another hand's opposition is read on the same scale (HandView.spread_rad: 0 to pi over its range)
    adducted_below_rad: float = np.deg2rad(30.0)
    fully_abducted_from_rad: float = np.deg2rad(150.0)
    # flexion is read from the distal link, the part that bends "upward" (the cup's words): its angle from
    # the palm's plane, proximal + 42 deg rest + distal (0: the finger lies flat along the palm, 90: the
    # link points straight out of the palm, 180: it lies parallel to the palm again, pointing inward).
    # "Large" from 150 deg, within 30 deg of parallel to the palm or past it: the link is a floor under
    # the objects. Every cup of the 60 of 2026-12-16, 09e6250 labelled by eye has its three distal links at 156-199 deg on
    # average (docs/types.md)
    upward_from_rad: float = np.deg2rad(150.0)
    # where the objects lie in the hand, as the depth of their centres below the palm's face: a funnel holds
    # them in its wide end, among the converging proximal links, a cup on its floor, the curled distal
    # links, whose joints stand A2 sin(proximal) = 56-70 mm below the proximal axes. 38 mm, the middle of
    # the 36-41 mm over which the 90 tune grasps labelled by eye agree best, parts their funnels (mean depth
    # a grasp: median 30 mm, 31 of 40 within) from their cups (median 56 mm, 37 of 39 beyond); 2026-12-16, 09e6250
    # set 46 mm on 30 of them (docs/types.md)
    funnel_depth_m: float = 0.038
    # a finger "flexed till reaching a certain resistance": its motor target more than 10 deg
    # (3 closing steps of the paper's 3 deg) ahead of its proximal link
    resistance_lag_rad: float = np.deg2rad(10.0)
    # "a much larger volume" than a funnel: at least three objects
    basket_min_objects: int = 3


# A hand's own thresholds, on top of the defaults (set on the Barrett's labels), where its geometry parts the
# types elsewhere and a tune set labelled by eye on that hand says where. The Shadow hand's fingers are short
# (proximal 45 mm, the Barrett's 70): curled, they hold objects mostly 10-27 mm below the palm, which its
# labellers read as a cup on the hooked fingers and the Barrett's 38 mm as a funnel. 10 mm is where the rules
# agree best with the consensus of its tune set (tests/data/reference_labels_shadow_tray_tune.json: 7 of 23 at
# 5-10 mm, 6 at 12-15, 4 at 20-25, 3 at 30-38; docs/journal.md, "The Shadow hand's types against labels by eye")
HAND_THRESHOLDS = {"shadow": dict(funnel_depth_m=0.010)}


def hand_thresholds(hand=hands.DEFAULT, **changes) -> Thresholds:
    """The thresholds the rules read a hand's grasps with: the defaults, its own (HAND_THRESHOLDS), then `changes`."""
    name = hand if isinstance(hand, str) else hand.name
    return dataclasses.replace(Thresholds(), **{**HAND_THRESHOLDS.get(name, {}), **changes})


def finger_angle_rad(g: "Grasp", a: str, b: str) -> float:
    """The angle between fingers a and b's closing (by name), in [0, pi]."""
    return float(g.finger_angles[g.fingers.index(a), g.fingers.index(b)])


def opposed_pairs(g: "Grasp", fingers, t: "Thresholds") -> list:
    """The pairs of these fingers that close towards each other, in the hand's finger order."""
    fingers = [f for f in g.fingers if f in fingers]
    return [(a, b) for i, a in enumerate(fingers) for b in fingers[i + 1:]
            if finger_angle_rad(g, a, b) >= t.opposed_from_rad]


def object_groups(held_mask: np.ndarray, held_contacts: np.ndarray) -> list[np.ndarray]:
    """Connected components of held objects under object-object contact."""
    unseen, groups = set(np.flatnonzero(held_mask).tolist()), []
    while unseen:
        stack, group = [unseen.pop()], []
        while stack:
            i = stack.pop()
            group.append(i)
            for j in np.flatnonzero(held_contacts[i]):
                if j in unseen:
                    unseen.remove(j)
                    stack.append(j)
        groups.append(np.array(sorted(group)))
    return groups


@dataclasses.dataclass(frozen=True)
class Parts:
    """Which hand parts a set of held objects meets (touches, or presses: force above press_n)."""
    palm: bool
    link: frozenset  # fingers meeting it with the palmar face of the proximal or distal link (not the tip)
    tip: frozenset  # fingers meeting it with the fingertip
    side: frozenset  # fingers meeting it with the side of a link

    @property
    def palmar(self) -> frozenset:
        return self.link | self.tip

    @property
    def fingers(self) -> frozenset:
        return self.palmar | self.side

    @staticmethod
    def of(hit: np.ndarray, h: HandView) -> "Parts":
        """hit: (parts,) bool in the hand's part_names order."""
        which = lambda at: frozenset(f for f, parts in zip(h.fingers, h.parts) if hit[at(parts)].any())
        return Parts(palm=bool(hit[PALM]), link=which(lambda p: p[0]), tip=which(lambda p: p[1]),
                     side=which(lambda p: p[2]))

    @staticmethod
    def union(parts) -> "Parts":
        parts = list(parts)
        join = lambda field: frozenset().union(*(getattr(p, field) for p in parts))
        return Parts(palm=any(p.palm for p in parts), link=join("link"), tip=join("tip"), side=join("side"))

    def __str__(self) -> str:
        names = (["palm"] if self.palm else []) + [f"{k} {p}" for p, ks in (("link", self.link), ("tip", self.tip),
                                                                             ("side", self.side)) for k in sorted(ks)]
        return ", ".join(names) or "nothing"


@dataclasses.dataclass(frozen=True)
class Condition:
    name: str  # the paper's characteristic or words, as a condition
    held: bool
    measured: str  # the measured value(s) it was read from


class ObjectGroup(NamedTuple):
    """Held objects joined by object-object contacts, and how the hand holds them."""
    objects: np.ndarray  # object indices
    touch: "Parts"  # the hand parts any of them touches
    press: "Parts"  # the hand parts pressing any of them
    squeezed: bool  # two of them press on each other


@dataclasses.dataclass(frozen=True)
class Grasp:
    """One grasp as the rules read it (all at the moment after the hold)."""
    fingers: tuple  # the hand's finger names, in order
    finger_angles: np.ndarray  # (fingers, fingers) the angle between each two fingers' closing (rad)
    spread_rad: float  # the opposition on the Barrett's scale (HandView.spread_rad)
    distal_link_rad: np.ndarray  # (fingers,) each last link's angle from the palm's plane (Thresholds.upward_from_rad)
    depth_m: np.ndarray  # (objects,) each object's centre below the palm's face (NaN: not held or not recorded)
    stopped: frozenset  # fingers whose motor ran ahead of the link by resistance_lag_rad
    groups: list[ObjectGroup]
    forces: bool  # False for schema-1 data: every touch counts as a press
    thresholds: Thresholds = Thresholds()  # what it was read with: the rules' default for it (hand_thresholds)

    @property
    def held_count(self) -> int:
        return sum(len(group.objects) for group in self.groups)

    @property
    def mean_depth_m(self) -> float:
        """Mean depth of the held objects below the palm's face (NaN if unknown)."""
        objects = np.concatenate([group.objects for group in self.groups]) if self.groups else np.zeros(0, int)
        depths = self.depth_m[objects]
        return float(depths.mean()) if len(depths) and np.isfinite(depths).all() else float("nan")

    def only(self, groups) -> "Grasp":
        """The same hand holding only these groups (what a shape type is read over)."""
        return dataclasses.replace(self, groups=list(groups))

    @property
    def touch(self) -> Parts:  # parts any held object touches
        return Parts.union(group.touch for group in self.groups)

    @property
    def press(self) -> Parts:  # parts pressing a held object
        return Parts.union(group.press for group in self.groups)

    @property
    def squeezed(self) -> bool:  # some two held objects press on each other
        return any(group.squeezed for group in self.groups)


def read_grasp(held_mask, held_contacts, contact_parts, joint_angles, finger_target_final, hand_force_n=None,
               object_force_n=None, held_pose_palm=None, t: Thresholds | None = None, hand=hands.DEFAULT) -> Grasp:
    """The rules' view of one grasp from its record fields (joint_angles: those read after the hold;
    held_pose_palm: None where not recorded, then where the objects lie is unknown); t: the hand's
    thresholds (hand_thresholds) by default."""
    h = view(hand)
    t = hand_thresholds(h.hand) if t is None else t
    held_mask = np.asarray(held_mask, bool)
    touch = part_touch(np.asarray(contact_parts)) & held_mask[:, None]
    forces = hand_force_n is not None
    press = (np.asarray(hand_force_n) > t.press_n) & touch if forces else touch
    held_contacts = np.asarray(held_contacts, bool)
    pressed_together = (np.asarray(object_force_n) > t.press_n) & held_contacts if forces else held_contacts
    joints = np.asarray(joint_angles, float)
    lag = h.lag_rad(np.asarray(finger_target_final, float), joints)
    depth = (np.full(len(held_mask), np.nan) if held_pose_palm is None
             else object_depth_m(held_mask, held_pose_palm, h.hand.palm_face_m))
    groups = [ObjectGroup(g, Parts.of(touch[g].any(0), h), Parts.of(press[g].any(0), h),
                          bool(pressed_together[np.ix_(g, g)].any()))
              for g in object_groups(held_mask, held_contacts)]
    return Grasp(fingers=h.fingers, finger_angles=h.finger_angles_rad(joints), spread_rad=float(h.spread_rad(joints)),
                 distal_link_rad=h.distal_link_rad(joints), depth_m=depth,
                 stopped=frozenset(k for k, l in zip(h.fingers, lag) if l >= t.resistance_lag_rad),
                 groups=groups, forces=forces, thresholds=t)


def object_depth_m(held_mask, held_pose_palm, palm_face_m: float) -> np.ndarray:
    """(..., objects) each held object's centre below the palm's face (NaN where not held)."""
    depth = np.asarray(held_pose_palm, float)[..., 2] - palm_face_m
    return np.where(np.asarray(held_mask, bool), depth, np.nan)


def _deg(rad: float) -> str:
    return f"{np.rad2deg(rad):.0f} deg"


def _abduction(g: Grasp, t: Thresholds) -> str:
    return ("adducted" if g.spread_rad < t.adducted_below_rad else "fully abducted"
            if g.spread_rad >= t.fully_abducted_from_rad else "partially abducted")


def _bent_up(g: Grasp, fingers, t: Thresholds) -> tuple[bool, str]:
    """Whether these fingers (all if none) have their distal links bent upward on average, and the angles."""
    fingers = [f for f in g.fingers if f in fingers] or list(g.fingers)
    angles = g.distal_link_rad[[g.fingers.index(f) for f in fingers]]
    text = ", ".join(f"{k} {_deg(a)}" for k, a in zip(fingers, angles)) + f"; upward from {_deg(t.upward_from_rad)}"
    return bool(angles.mean() >= t.upward_from_rad), text


def _spread_conditions(g: Grasp, t: Thresholds) -> dict[str, Condition]:
    spread = f"spread {_deg(g.spread_rad)} ({_abduction(g, t)})"
    return dict(
        adducted=Condition("loosely adducted", g.spread_rad < t.adducted_below_rad, spread),
        # a gap between the fingers short of full abduction; on the Barrett F1 and F2 stand 25 mm apart at spread 0
        partial=Condition("partially abducted (a gap between the fingers)", g.spread_rad < t.fully_abducted_from_rad,
                          spread),
        full=Condition("fully abducted (spread as wide as possible)", g.spread_rad >= t.fully_abducted_from_rad,
                       spread))


def _flexion_conditions(g: Grasp, t: Thresholds) -> dict[str, Condition]:
    # the table's "opposable thumb": a funnel's fingers close towards each other round the objects (the
    # hand has an opposed pair at its spread, up to 120 deg), a cup's objects rest: no two opposed fingers
    # press one between them (on the Barrett F3 faces F1 and F2 at most spreads, and the paper still
    # shows a Barrett cup)
    facing = opposed_pairs(g, g.fingers, t)
    squeezing = sorted({pair for group in g.groups for pair in opposed_pairs(g, group.press.palmar, t)})
    bent, angles = _bent_up(g, g.touch.fingers, t)
    # the cup's words are "All fingers are bending upward": the hand's three, not only those the objects touch
    # (objects on one curled finger beside two others curled as far still lie in a cup)
    all_bent, all_angles = _bent_up(g, (), t)
    return dict(
        thumb=Condition("opposable thumb: the hand's fingers close towards each other", bool(facing),
                        f"opposed {facing}"),
        no_thumb=Condition("no opposable thumb: no two opposed fingers press an object between them", not squeezing,
                           f"pressing opposed {squeezing}"),
        small=Condition("small flexion: the touching fingers' distal links not bent upward", not bent,
                        f"distal links {angles}"),
        large=Condition("large flexion: all fingers' distal links bend upward", all_bent and bool(g.touch.fingers),
                        f"distal links {all_angles}"),
        resistance=Condition("resistance-based flexion: at least two fingers stopped by the objects or pressing them",
                             len(g.stopped | g.press.palmar) >= 2,
                             f"stopped {sorted(g.stopped)}, pressing {sorted(g.press.palmar)}"))


def _contact_conditions(g: Grasp) -> dict[str, Condition]:
    palmar = f"palmar faces of {sorted(g.touch.palmar)}"
    return dict(
        palm=Condition("palm contact", g.touch.palm, f"palm touched: {g.touch.palm}"),
        # a funnel's wide end is the palm: objects filling it may touch the palm, none is held against it
        palm_free=Condition("finger contact (the palm holds nothing: no press on it)", not g.press.palm,
                            f"palm pressing: {g.press.palm}"),
        no_palm=Condition("finger contact only (no palm)", not g.touch.palm, f"palm touched: {g.touch.palm}"),
        all_fingers=Condition("all fingers touch the objects with palmar faces", len(g.touch.palmar) == len(g.fingers),
                              palmar),
        carried=Condition("fingers carry the objects on their palmar faces", len(g.touch.palmar) >= 1, palmar))


def _placement_conditions(g: Grasp, t: Thresholds) -> dict[str, Condition]:
    depth = g.mean_depth_m
    where = f"mean depth {depth * 1000:.0f} mm below the palm, a funnel's within {t.funnel_depth_m * 1000:.0f} mm"
    squeezed = f"objects pressed together: {g.squeezed}"
    return dict(
        inside=Condition("the objects lie in the funnel's wide end, near the palm", bool(depth < t.funnel_depth_m),
                         where),
        on_floor=Condition("the objects lie out on the fingers' curl, far from the palm",
                           bool(depth >= t.funnel_depth_m), where),
        squeezed=Condition("the objects are squeezed together", g.squeezed, squeezed),
        # "The objects are squeezed together [in an inverse basket] ... while the objects in the funnel ... could rest"
        resting=Condition("the objects rest, not squeezed together", not g.squeezed, squeezed),
        volume=Condition(f"a large volume: at least {t.basket_min_objects} objects",
                         g.held_count >= t.basket_min_objects, f"{g.held_count} held"))


def _track_conditions(g: Grasp, t: Thresholds) -> dict[str, Condition]:
    facing = opposed_pairs(g, g.fingers, t)
    rails = [(a, b) for i, a in enumerate(g.fingers) for b in g.fingers[i + 1:]
             if finger_angle_rad(g, a, b) < t.parallel_below_rad
             and any({a, b} <= group.touch.palmar for group in g.groups)]
    # tracks need the table's opposable thumb, a third finger that may "block the end of the tracks": with all
    # fingers curled to one side, two of them under the objects are the cup's spoon, not tracks. And the third
    # finger blocks as a wall, its distal link not bent upward: where it curls under the objects as well, "all
    # fingers are bending upward to form a space", the cup (three labellers by the guide read these as cups)
    walls = sorted({k for pair in rails for k in set(g.fingers) - set(pair)
                    if g.distal_link_rad[g.fingers.index(k)] < t.upward_from_rad and any(k in pair_ for pair_ in facing)})
    return dict(
        on_rails=Condition("objects on two tracks: one object group lies on two fingers closing the same way",
                           bool(rails), f"rails {rails}"),
        blocked=Condition("a third finger faces the tracks as a wall that may block their end (not bent upward)",
                          bool(walls), f"rails {rails}, opposed {facing}, walls {walls}"),
        off_track=Condition("not on tracks: no two fingers closing the same way under one object group with a third "
                            "finger facing them as a wall", not (rails and walls), f"rails {rails}, walls {walls}"))


# Each whole-hand type's conditions, by the names of the conditions above.
# The table's "partially abducted" is not asked of a cup: every Barrett spread leaves a gap of 25 mm or
# more between neighbouring fingers, and its full spread is where the fingers stand on one side, the
# cup's "no opposable thumb" (docs/types.md).
# Nor are the table's opposable thumb and partial abduction asked of a funnel: past 120 deg of spread no
# two Barrett fingers close towards each other, and past 150 deg they are fully abducted, yet there the
# three labellers read objects near the palm as a funnel (the curled fingers converge to their tips
# in the side and front views, the guide's V) and objects out on the curl as a cup, as at every other
# spread: past 120 deg the five reference sets tests/data/reference_labels_s11*.json hold 6 funnels and 8
# cups by consensus, and the depth parts 10 of the 14 as the labellers do, "a cup however deep" 8 (docs/types.md).
# The table's "small" flexion is not asked of funnels and tracks: a Barrett funnel's fingers converge
# with their proximal links past 115 deg, their distal links at 190-220 deg, bent further than any
# cup's, and a Barrett's tracks are two side-by-side fingers curled into rails under the objects (every
# success on rails has its distal links past 150 deg); where the objects lie tells a funnel from a cup
# or tracks by eye, and the rails tell tracks from a cup (docs/types.md)
SHAPE_TYPE_CONDITIONS = {
    "cylindrical": ("adducted", "resistance", "palm", "all_fingers"),
    "funnel": ("palm_free", "inside", "resting"),
    "cup": ("no_thumb", "large", "no_palm", "carried", "on_floor", "off_track"),
    "tracks": ("thumb", "partial", "no_palm", "on_rails", "blocked", "on_floor"),
    "inverse_basket": ("thumb", "partial", "small", "palm", "all_fingers", "squeezed", "volume"),
    "max": ("thumb", "full", "small", "palm", "all_fingers"),
}


def shape_conditions(g: Grasp, t: Thresholds) -> dict[str, list[Condition]]:
    """Whole-hand types, each as the paper's words and its characteristics table read them."""
    conditions = {**_spread_conditions(g, t), **_flexion_conditions(g, t), **_contact_conditions(g),
                  **_placement_conditions(g, t), **_track_conditions(g, t)}
    return {name: [conditions[c] for c in names] for name, names in SHAPE_TYPE_CONDITIONS.items()}


def function_conditions(g: Grasp, group: ObjectGroup, t: Thresholds) -> dict[str, list[Condition]]:
    """One object group's function types: what presses it, read from the forces."""
    touch, press = group.touch, group.press
    p = f"pressed by {press}" + ("" if g.forces else " (no forces in this data set: touches)")
    no_palm = Condition("the palm does not press it", not press.palm, p)
    tips_only = press.tip - press.link
    links = press.link - press.tip
    tip_pairs = opposed_pairs(g, tips_only, t)
    link_pairs = opposed_pairs(g, links, t)
    tip_on_finger = [(a, b) for a in sorted(press.tip) for b in sorted(press.link - {a})
                     if finger_angle_rad(g, a, b) >= t.opposed_from_rad]
    return {
        "abduction_clip": [Condition("the sides of two fingers press it", len(press.side) >= 2, p),
                           Condition("only the sides (no palmar face presses it)", not press.palmar, p), no_palm],
        "finger_palm_clip": [Condition("the palm presses it", press.palm, p),
                             Condition("exactly one finger presses it against the palm", len(press.palmar) == 1, p)],
        "finger_finger_clip": [Condition("the palmar link faces of two opposed fingers press it", bool(link_pairs), p),
                               Condition("two fingers, a subset of the hand", len(press.fingers) == 2, p),
                               Condition("no fingertip presses it", not press.tip, p), no_palm],
        "fingertip_fingertip_pinch": [Condition("the tips of two opposed fingers press it", bool(tip_pairs), p),
                                      Condition("no link face presses it", not press.link, p),
                                      Condition("no more than two tips", len(tips_only) == 2, p), no_palm],
        "fingertip_finger_pinch": [Condition("a tip presses it on an opposed finger's link face", bool(tip_on_finger), p),
                                   Condition("two fingers, a subset of the hand", len(press.fingers) == 2, p),
                                   no_palm],
        "multi_finger_pinch": [Condition("three or more fingertips press it (tripod)", len(tips_only) >= 3, p),
                               Condition("opposable thumb: two of the tips close towards each other", bool(tip_pairs), p),
                               Condition("no link face presses it", not press.link, p), no_palm],
    }


def _fits(conditions) -> bool:
    return all(c.held for c in conditions)


def function_type(g: Grasp, group: ObjectGroup, t: Thresholds) -> str | None:
    """The first function type (in TYPES order) that one object group fits, or None."""
    for name, conditions in function_conditions(g, group, t).items():
        if _fits(conditions):
            return name
    return None


def contained(g: Grasp, t: Thresholds) -> Grasp:
    """The hand holding only the groups no function type holds: what the shape types are read over, so
    that a cup beside a finger-palm clip is still a cup (the paper's "Cup & Finger-palm clip")."""
    return g.only(group for group in g.groups if function_type(g, group, t) is None)


def grasp_types(g: Grasp, t: Thresholds | None = None) -> np.ndarray:
    """(len(TYPES),) counts: 1 for a whole-hand type, the number of groups for a function type."""
    t = g.thresholds if t is None else t
    counts = np.zeros(len(TYPES), np.int64)
    for group in g.groups:
        name = function_type(g, group, t)
        if name is not None:
            counts[TYPES.index(name)] += 1
    rest = contained(g, t)
    if rest.held_count:  # one hand forms one shape: the first that fits, the palm's wrap before the funnel
        name = next((n for n, conditions in shape_conditions(rest, t).items() if _fits(conditions)), None)
        if name is not None:
            counts[TYPES.index(name)] = 1
    return counts


def closest(g: Grasp, t: Thresholds | None = None) -> tuple[str, list[Condition]]:
    """The type with the fewest failed conditions (ties: the larger share held) and those failures."""
    t = g.thresholds if t is None else t
    candidates = list(shape_conditions(g, t).items())
    for group in g.groups:
        candidates += list(function_conditions(g, group, t).items())
    name, conditions = min(candidates, key=lambda nc: (sum(not c.held for c in nc[1]),
                                                       -sum(c.held for c in nc[1]) / len(nc[1])))
    return name, [c for c in conditions if not c.held]


# The conditions that make each shape type what it is: a grasp without one of them is not near the type,
# however many others hold (the exclusions, "no palm", "not squeezed", hold whenever little touches).
# Each function type's is its first condition: what presses the group.
SHAPE_TYPE_DEFINING = {
    "cylindrical": ("resistance", "all_fingers"),  # a wrap: every finger round the objects, stopped on them
    "funnel": ("inside",),
    "cup": ("large", "carried", "on_floor"),
    "tracks": ("on_rails",),
    "inverse_basket": ("all_fingers", "squeezed", "volume"),
    "max": ("full", "all_fingers"),
}


def _defining(name: str, conditions: list) -> list:
    if name in SHAPE_TYPE_DEFINING:
        names = SHAPE_TYPE_CONDITIONS[name]
        return [c for c, key in zip(conditions, names) if key in SHAPE_TYPE_DEFINING[name]]
    return conditions[:1]


def one_short(g: Grasp, t: Thresholds | None = None) -> dict[str, str]:
    """type -> the one condition that failed, for each type this grasp is not but would be with one more
    condition held, its defining ones all held (shape types over the groups no function type holds,
    function types over any group): what keeps a rare type rare."""
    t = g.thresholds if t is None else t
    counts, rest = grasp_types(g, t), contained(g, t)
    candidates = list(shape_conditions(rest, t).items()) if rest.held_count else []
    for group in g.groups:
        candidates += list(function_conditions(g, group, t).items())
    short = {}
    for name, conditions in candidates:
        failed = [c.name for c in conditions if not c.held]
        if len(failed) == 1 and all(c.held for c in _defining(name, conditions)) and not counts[TYPES.index(name)]:
            short.setdefault(name, failed[0])
    return short


def explain(g: Grasp, t: Thresholds | None = None) -> str:
    """Each type's conditions as held or failed, with the measured values."""
    t = g.thresholds if t is None else t
    lines = [f"spread {_deg(g.spread_rad)} ({_abduction(g, t)}); distal links from the palm's plane "
             + ", ".join(f"{k} {_deg(a)}" for k, a in zip(g.fingers, g.distal_link_rad))
             + f"; objects {g.mean_depth_m * 1000:.0f} mm below the palm on average"
             + f"; stopped by resistance {sorted(g.stopped)}; {g.held_count} held in {len(g.groups)} group(s)"
             + ("" if g.forces else "; no forces (schema 1): a touch counts as a press"),
             f"touching: {g.touch}; pressing (> {t.press_n} N): {g.press}", ""]

    def block(title, conditions):
        lines.append(f"{title}: {'FITS' if _fits(conditions) else 'no'}")
        lines.extend(f"    [{'x' if c.held else ' '}] {c.name}: {c.measured}" for c in conditions)

    rest = contained(g, t)
    if rest.held_count:
        lines.append(f"shape types, over the {rest.held_count} held object(s) no function type holds:")
        for name, conditions in shape_conditions(rest, t).items():
            block(PAPER_NAMES[name], conditions)
    else:
        lines.append("shape types: none to read, a function type holds every group")
    for i, group in enumerate(g.groups):
        lines.append(f"\ngroup {i}: objects {group.objects.tolist()}, touching {group.touch}")
        for name, conditions in function_conditions(g, group, t).items():
            block("  " + PAPER_NAMES[name], conditions)
    counts = grasp_types(g, t)
    lines.append(f"\nlabel: {label_name(counts)}")
    if not counts.any():
        name, failed = closest(g, t)
        lines.append(f"closest: {PAPER_NAMES[name]}, failed: " + "; ".join(c.name for c in failed))
    return "\n".join(lines)


def grasp_of(records: dict, i: int, t: Thresholds | None = None, hand=hands.DEFAULT) -> Grasp:
    """Row i of `records` (mogx.analysis.features.grasp_records) as the rules read it."""
    forces = "hand_force_n" in records
    return read_grasp(records["held_mask"][i], records["held_contacts"][i], records["contact_parts"][i],
                      records[LIFTED_JOINTS][i], records["finger_target_final"][i],
                      records["hand_force_n"][i] if forces else None,
                      records["object_force_n"][i] if forces else None, records["held_pose_palm"][i], t, hand)


def label_all(records: dict, t: Thresholds | None = None, hand=hands.DEFAULT) -> np.ndarray:
    """(N, len(TYPES)) type counts of every grasp in `records` (t: the hand's thresholds by default)."""
    n = len(records["grasp_id"])
    return (np.stack([grasp_types(grasp_of(records, i, t, hand)) for i in range(n)]) if n
            else np.zeros((0, len(TYPES)), np.int64))


def label_name(counts: np.ndarray) -> str:
    """'cup & finger_palm_clip', 'multiple abduction_clip', or 'unlabelled'."""
    parts = [("multiple " if c > 1 else "") + name for name, c in zip(TYPES, counts) if c > 0]
    return " & ".join(parts) if parts else UNLABELLED


def primary_type(counts: np.ndarray) -> str:
    """One type per grasp for colouring plots: a shape if any (it involves the whole hand), else the commonest."""
    if not counts.any():
        return UNLABELLED
    shape = counts[: len(SHAPE_TYPES)]
    if shape.any():
        return SHAPE_TYPES[int(np.argmax(shape))]
    return FUNCTION_TYPES[int(np.argmax(counts[len(SHAPE_TYPES):]))]
