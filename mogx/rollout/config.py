"""GraspConfig: every time, rate and range of the grasp routine, validated.

Times in seconds, lengths in metres, angles in radians unless a name says _deg.
"""

import dataclasses
import json
import math

from mogx.models.scene import TIMESTEP_S

STOP_DISTRIBUTIONS = ("uniform", "geometric")


def _range_field(name, value, lo, hi, unit):
    a, b = value
    if not (math.isfinite(a) and math.isfinite(b) and lo <= a <= b <= hi):
        raise ValueError(f"GraspConfig.{name} must be an interval (a, b) with {lo} <= a <= b <= {hi} {unit}, "
                         f"got {value!r}")


def _scalar_field(name, value, lo, hi, unit, lo_open=False):
    ok = isinstance(value, (int, float)) and math.isfinite(value) and (lo < value if lo_open else lo <= value) \
        and value <= hi
    if not ok:
        bracket = "(" if lo_open else "["
        raise ValueError(f"GraspConfig.{name} must be in {bracket}{lo}, {hi}] {unit}, got {value!r}")


@dataclasses.dataclass(frozen=True)
class GraspConfig:
    """The stochastic grasp routine of the paper, with mogx's defaults (docs/journal.md says why)."""

    # physics and control rates
    timestep_s: float = TIMESTEP_S
    control_tick_s: float = 0.04
    # approach: wrist pose over the bin, relative to the bin centre; an interval (a, a) fixes a value
    x_range_m: tuple = (-0.03, 0.03)
    y_range_m: tuple = (-0.03, 0.03)
    yaw_range_rad: tuple = (0.0, 2 * math.pi)
    spread_range_rad: tuple = (0.0, math.pi)
    preshape_rad: float = 0.9  # finger flexion while approaching: an open claw that blocks can enter (measured best)
    # descent: the palm is aimed this far below the pile's top (the wrist force bounds the push)
    depth_range_m: tuple = (0.05, 0.09)
    descend_speed_m_s: float = 0.3
    close_lead_ticks: int = 0  # the closing starts this many ticks before the wrist target reaches its goal
    wiggle_m: float = 0.0  # radius of a circle the wrist target stirs through during descent and closing
    wiggle_period_s: float = 0.5
    # closing: the biased random walk of the paper
    p_flex: float = 0.7
    q_extend: float = 0.1
    step_deg: float = 3.0
    stop: str = "uniform"  # distribution of the closing tick count
    stop_ticks: tuple = (25, 60)  # uniform: [a, b]; geometric: a + Geom(1/(b - a)) capped at b
    # lift and hold
    lift_height_m: float = 0.15  # palm above the bin's rim at the end of the lift
    lift_speed_m_s: float = 0.6
    hold_s: float = 0.4
    # evaluation
    held_margin_m: float = 0.02  # a held object's centre is this far above the rim
    held_radius_m: float = 0.25  # and this close to the palm
    # end a grasp early once nothing can be held any more (policy.outcome_decided); saves the
    # rest of the lift and hold of empty grasps, and changes no held count (docs/journal.md)
    early_end: bool = True
    # settled piles a grasp draws its start from
    n_piles: int = 8

    def __post_init__(self):
        _scalar_field("timestep_s", self.timestep_s, 0.0, 0.01, "s", lo_open=True)
        _scalar_field("control_tick_s", self.control_tick_s, self.timestep_s, 1.0, "s")
        ratio = self.control_tick_s / self.timestep_s
        if abs(ratio - round(ratio)) > 1e-6:
            raise ValueError(f"GraspConfig.control_tick_s must be a whole number of timesteps "
                             f"({self.timestep_s} s), got {self.control_tick_s}")
        _range_field("x_range_m", self.x_range_m, -0.5, 0.5, "m")
        _range_field("y_range_m", self.y_range_m, -0.5, 0.5, "m")
        _range_field("yaw_range_rad", self.yaw_range_rad, -2 * math.pi, 2 * math.pi, "rad")
        _range_field("spread_range_rad", self.spread_range_rad, 0.0, math.pi, "rad")
        _scalar_field("preshape_rad", self.preshape_rad, 0.0, math.radians(140), "rad")
        _range_field("depth_range_m", self.depth_range_m, -0.2, 0.2, "m")
        _scalar_field("descend_speed_m_s", self.descend_speed_m_s, 0.0, 2.0, "m/s", lo_open=True)
        _scalar_field("wiggle_m", self.wiggle_m, 0.0, 0.03, "m")
        _scalar_field("wiggle_period_s", self.wiggle_period_s, self.control_tick_s, 5.0, "s")
        _scalar_field("p_flex", self.p_flex, 0.0, 1.0, "")
        _scalar_field("q_extend", self.q_extend, 0.0, 1.0 - self.p_flex, "(p_flex + q_extend <= 1)")
        _scalar_field("step_deg", self.step_deg, 0.0, 30.0, "deg", lo_open=True)
        if self.stop not in STOP_DISTRIBUTIONS:
            raise ValueError(f"GraspConfig.stop must be one of {', '.join(STOP_DISTRIBUTIONS)}, got {self.stop!r}")
        a, b = self.stop_ticks
        if not (isinstance(a, int) and isinstance(b, int) and 1 <= a <= b <= 1000):
            raise ValueError(f"GraspConfig.stop_ticks must be integers 1 <= a <= b <= 1000, got {self.stop_ticks!r}")
        if not (isinstance(self.close_lead_ticks, int) and 0 <= self.close_lead_ticks < a):
            raise ValueError(f"GraspConfig.close_lead_ticks must be an integer in [0, stop_ticks[0] = "
                             f"{a}), got {self.close_lead_ticks!r}")
        _scalar_field("lift_height_m", self.lift_height_m, 0.05, 1.0, "m")
        _scalar_field("lift_speed_m_s", self.lift_speed_m_s, 0.0, 2.0, "m/s", lo_open=True)
        _scalar_field("hold_s", self.hold_s, 0.0, 10.0, "s")
        _scalar_field("held_margin_m", self.held_margin_m, 0.0, 0.5, "m")
        _scalar_field("held_radius_m", self.held_radius_m, 0.05, 1.0, "m")
        if not isinstance(self.early_end, bool):
            raise ValueError(f"GraspConfig.early_end must be True or False, got {self.early_end!r}")
        if not (isinstance(self.n_piles, int) and 1 <= self.n_piles <= 1024):
            raise ValueError(f"GraspConfig.n_piles must be an integer in [1, 1024], got {self.n_piles!r}")

    @property
    def substeps(self) -> int:
        """Physics steps per control tick."""
        return round(self.control_tick_s / self.timestep_s)

    def to_json(self) -> str:
        return json.dumps(dataclasses.asdict(self), sort_keys=True)

    @classmethod
    def from_json(cls, text: str) -> "GraspConfig":
        fields = json.loads(text)
        return cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in fields.items()})
