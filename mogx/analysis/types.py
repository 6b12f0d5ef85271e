"""The paper's 12 multi-object grasp types, labelled by rule (docs/types.md quotes each rule's source).

A grasp is read at two levels, as the paper does ("per object or group of objects"):
  - the whole hand for the shape-based types (their shapes "usually involve all fingers"),
  - each group of held objects (held objects joined by object-object contacts) for
    the function-based types, which "usually involve a subset of fingers".
So a grasp's labels are a multiset: `type_counts[t]` groups (or the hand) show type t.
Two groups of one type make "multiple <type>"; several types make a combination.
Grasps no rule fits are "unlabelled".
"""

import dataclasses

import numpy as np

from mogx.analysis.features import PROXIMAL, SPREAD, part_touch
from mogx.models import barrett_constants as bh
from mogx.rollout.evaluate import PALM, finger_bit

SHAPE_TYPES = ("cylindrical", "funnel", "cup", "tracks", "inverse_basket", "max")
FUNCTION_TYPES = ("abduction_clip", "finger_palm_clip", "finger_finger_clip", "fingertip_fingertip_pinch",
                  "fingertip_finger_pinch", "multi_finger_pinch")
TYPES = SHAPE_TYPES + FUNCTION_TYPES
PAPER_NAMES = {"cylindrical": "Cylindrical", "funnel": "Funnel", "cup": "Cup", "tracks": "Tracks",
               "inverse_basket": "Inverse basket", "max": "Max", "abduction_clip": "Abduction clip (scissors)",
               "finger_palm_clip": "Finger-palm clip", "finger_finger_clip": "Finger-finger clip",
               "fingertip_fingertip_pinch": "Fingertip-fingertip pinch",
               "fingertip_finger_pinch": "Fingertip-finger pinch", "multi_finger_pinch": "Multi-finger pinch (tripod)"}
# The paper's Table of types: the Barrett hand showed 8 of the 12 (N/A for the other four)
PAPER_BARRETT_TYPES = frozenset(TYPES) - {"inverse_basket", "max", "finger_finger_clip", "multi_finger_pinch"}
UNLABELLED = "unlabelled"


@dataclasses.dataclass(frozen=True)
class Thresholds:
    """The numbers behind the paper's words (docs/types.md says why each)."""
    adducted_below_rad: float = np.deg2rad(30.0)  # "loosely adducted": F1 and F2 nearly side by side
    fully_abducted_from_rad: float = np.deg2rad(150.0)  # "fully abducted": spread near its 180 deg stop
    opposed_from_rad: float = np.deg2rad(120.0)  # two fingers close towards each other
    parallel_below_rad: float = np.deg2rad(90.0)  # two fingers close the same way: tracks
    large_flexion_from_rad: float = np.deg2rad(75.0)  # mean proximal flexion, "small" below, "large" above
    resistance_lag_rad: float = np.deg2rad(10.0)  # motor ahead of the link: the finger was stopped
    basket_min_objects: int = 3  # "a much larger volume" than a funnel


def closing_directions_rad(spread_rad: float) -> np.ndarray:
    """Each finger's closing direction in the palm plane (F3 fixed; F1, F2 turned by the spread)."""
    return np.array([np.pi / 2 - spread_rad, np.pi / 2 + spread_rad, -np.pi / 2])


def finger_angle_rad(spread_rad: float, a: int, b: int) -> float:
    """The angle between fingers a and b's closing directions (1-based), in [0, pi]."""
    d = closing_directions_rad(spread_rad)
    diff = abs(d[a - 1] - d[b - 1]) % (2 * np.pi)
    return float(min(diff, 2 * np.pi - diff))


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
class Touch:
    """Which hand parts a set of held objects touches."""
    palm: bool
    link: frozenset  # fingers touching with the palmar face of the proximal or distal link (not the tip)
    tip: frozenset  # fingers touching with the fingertip
    side: frozenset  # fingers touching with the side of a link

    @property
    def palmar(self) -> frozenset:
        return self.link | self.tip

    @property
    def tip_only(self) -> frozenset:
        return self.tip - self.link

    @property
    def any_finger(self) -> frozenset:
        return self.palmar | self.side

    @staticmethod
    def of(touch_parts: np.ndarray) -> "Touch":
        """touch_parts: (objects, parts) bool of the objects in question."""
        hit = touch_parts.any(0)
        fingers = lambda *parts: frozenset(k for k in bh.FINGERS if any(hit[finger_bit(k, p)] for p in parts))
        return Touch(palm=bool(hit[PALM]), link=fingers("proximal", "distal"), tip=fingers("tip"),
                     side=fingers("side"))


def _opposed_pair(fingers, spread_rad: float, t: Thresholds) -> bool:
    fingers = sorted(fingers)
    return any(finger_angle_rad(spread_rad, a, b) >= t.opposed_from_rad
               for i, a in enumerate(fingers) for b in fingers[i + 1:])


def shape_types(hand: Touch, spread_rad: float, mean_flexion_rad: float, stopped: int, held_count: int,
                objects_touch: bool, t: Thresholds) -> set:
    """Whole-hand types from the characteristics table (opposition, abduction, flexion, contacts)."""
    opposition = _opposed_pair(bh.FINGERS, spread_rad, t)
    adducted = spread_rad < t.adducted_below_rad
    fully = spread_rad >= t.fully_abducted_from_rad
    partial = not adducted and not fully
    small_flexion = mean_flexion_rad < t.large_flexion_from_rad
    all_fingers = hand.palmar == frozenset(bh.FINGERS)
    found = set()
    if opposition and adducted and hand.palm and all_fingers and stopped >= 2:
        found.add("cylindrical")
    if opposition and partial and small_flexion and not hand.palm and all_fingers and len(hand.tip) >= 2:
        found.add("funnel")
    if not opposition and not small_flexion and len(hand.palmar) >= 2:
        found.add("cup")
    rails = [(a, b) for a, b in ((1, 2), (1, 3), (2, 3))
             if {a, b} <= hand.link and finger_angle_rad(spread_rad, a, b) < t.parallel_below_rad]
    if partial and small_flexion and not hand.palm and rails:
        found.add("tracks")
    if (opposition and partial and small_flexion and hand.palm and all_fingers and objects_touch
            and held_count >= t.basket_min_objects):
        found.add("inverse_basket")
    if opposition and fully and small_flexion and hand.palm and all_fingers:
        found.add("max")  # needs opposition at full spread: the Barrett's kinematics cannot give it
    return found


def function_type(group: Touch, spread_rad: float, t: Thresholds) -> str | None:
    """The function-based type of one group of held objects, or None."""
    if len(group.side) >= 2 and not group.palm:
        return "abduction_clip"
    if group.palm and len(group.palmar) == 1:
        return "finger_palm_clip"
    if group.palm:
        return None
    tip_only, link = group.tip_only, group.link
    if len(tip_only) >= 3 and not link:
        return "multi_finger_pinch"
    if len(tip_only) == 2 and not link and _opposed_pair(tip_only, spread_rad, t):
        return "fingertip_fingertip_pinch"
    if len(tip_only) == 1 and len(link) == 1 and _opposed_pair(tip_only | link, spread_rad, t):
        return "fingertip_finger_pinch"
    if len(link) == 2 and not tip_only and _opposed_pair(link, spread_rad, t):
        return "finger_finger_clip"
    return None


def label_grasp(held_mask, held_contacts, contact_parts, joint_angles, finger_target_final,
                t: Thresholds = Thresholds()) -> np.ndarray:
    """(len(TYPES),) counts: 1 for a whole-hand type, the number of groups for a function type."""
    counts = np.zeros(len(TYPES), np.int64)
    held_mask = np.asarray(held_mask, bool)
    if held_mask.sum() < 1:
        return counts
    touch = part_touch(np.asarray(contact_parts)) & held_mask[:, None]
    spread = float(np.asarray(joint_angles)[SPREAD][0])
    proximal = np.asarray(joint_angles)[PROXIMAL]
    stopped = int((np.asarray(finger_target_final) - proximal >= t.resistance_lag_rad).sum())
    groups = object_groups(held_mask, np.asarray(held_contacts))
    objects_touch = any(len(g) > 1 for g in groups)
    for name in shape_types(Touch.of(touch), spread, float(proximal.mean()), stopped, int(held_mask.sum()),
                            objects_touch, t):
        counts[TYPES.index(name)] = 1
    for g in groups:
        name = function_type(Touch.of(touch[g]), spread, t)
        if name is not None:
            counts[TYPES.index(name)] += 1
    return counts


def label_all(records: dict, t: Thresholds = Thresholds()) -> np.ndarray:
    """(N, len(TYPES)) type counts of every grasp in `records` (mogx.analysis.features.grasp_records)."""
    fields = ("held_mask", "held_contacts", "contact_parts", "joint_angles", "finger_target_final")
    return np.stack([label_grasp(*(records[f][i] for f in fields), t=t) for i in range(len(records["grasp_id"]))]
                    ) if len(records["grasp_id"]) else np.zeros((0, len(TYPES)), np.int64)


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

