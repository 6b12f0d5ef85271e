"""The paper's stochastic grasp as pure JAX functions, shared by both backends.

Keys: a grasp's key is `fold_in(base_key, grasp_id)`; it splits into an approach
key (pose, depth, pile, stop tick) and a walk key, and the walk key is folded
with the tick number. So a grasp's controls depend only on (config, seed,
grasp_id), never on its batch, its slot in it, the backend or the machine.

Phases of one grasp, in control ticks from its start:
  [0, t_descend)            wrist target goes down at descend_speed to the goal
  [t_descend, t_close_end)  the closing: each finger target takes a random-walk step, while
                            the wrist target goes on down to the goal (close_lead_ticks) and holds
  [t_close_end, t_lift_end) wrist target rises at lift_speed to the lift height
  [t_lift_end, t_end)       hold still; then the grasp is evaluated
A grasp may end before t_end once its outcome is decided (outcome_decided).
"""

from typing import NamedTuple

import jax
import jax.numpy as jp
import numpy as np

from mogx.models import barrett_constants as bh
from mogx.rollout.config import GraspConfig

DESCEND_SETTLE_TICKS = 3  # ticks at the goal before closing, for the wrist servo to arrive
CLEAR_MARGIN_M = 0.01  # the hand's lowest point above every object's top, to count as clear
RESTING_SPEED_M_S = 0.05  # every object slower than this: none is in flight


class GraspPlan(NamedTuple):
    """What a grasp's key decides before it starts (one row per grasp)."""
    x_m: jax.Array
    y_m: jax.Array
    yaw_rad: jax.Array
    spread_rad: jax.Array
    depth_m: jax.Array
    pile: jax.Array  # index of the settled pile it starts from
    stop_tick: jax.Array  # closing ticks before the random stop


class Schedule(NamedTuple):
    """Heights (wrist z, m) and phase ends (ticks) of one grasp."""
    hover_z: jax.Array
    goal_z: jax.Array
    lift_z: jax.Array
    t_descend: jax.Array
    t_close_end: jax.Array
    t_lift_end: jax.Array
    t_end: jax.Array


def grasp_keys(seed: int, grasp_ids) -> jax.Array:
    """One key per grasp id: fold_in(PRNGKey(seed), grasp_id)."""
    base_key = jax.random.PRNGKey(seed)
    return jax.vmap(lambda i: jax.random.fold_in(base_key, i))(jp.asarray(grasp_ids, dtype=jp.uint32))


def _uniform(key, interval):
    lo, hi = interval
    return jax.random.uniform(key, (), minval=lo, maxval=hi) if hi > lo else jp.asarray(float(lo))


def sample_plan(config: GraspConfig, key: jax.Array) -> GraspPlan:
    """The approach of one grasp, drawn from its key."""
    approach_key, _ = jax.random.split(key)
    kx, ky, kyaw, kspread, kdepth, kpile, kstop = jax.random.split(approach_key, 7)
    lo, hi = config.stop_ticks
    if config.stop == "uniform":
        stop = jax.random.randint(kstop, (), lo, hi + 1)
    else:  # geometric: a memoryless stop with mean (hi - lo) ticks after lo, capped at hi
        u = jax.random.uniform(kstop, (), minval=1e-12, maxval=1.0)
        rate = 1.0 / max(hi - lo, 1)
        stop = jp.minimum(lo + jp.floor(jp.log(u) / jp.log1p(-rate)).astype(jp.int32), hi)
    return GraspPlan(
        x_m=_uniform(kx, config.x_range_m), y_m=_uniform(ky, config.y_range_m),
        yaw_rad=_uniform(kyaw, config.yaw_range_rad), spread_rad=_uniform(kspread, config.spread_range_rad),
        depth_m=_uniform(kdepth, config.depth_range_m),
        pile=jax.random.randint(kpile, (), 0, config.n_piles), stop_tick=stop.astype(jp.int32))


def walk_key(key: jax.Array) -> jax.Array:
    return jax.random.split(key)[1]


def walk_step(config: GraspConfig, key: jax.Array, tick, target_rad: jax.Array) -> jax.Array:
    """One tick of the biased random walk: each finger's flexion target moves
    +step with probability p, -step with q, else stays; clipped to the joint range."""
    u = jax.random.uniform(jax.random.fold_in(walk_key(key), tick), (3,))
    direction = jp.where(u < config.p_flex, 1.0, jp.where(u < config.p_flex + config.q_extend, -1.0, 0.0))
    lo, hi = bh.PROXIMAL_RANGE_RAD
    return jp.clip(target_rad + direction * np.deg2rad(config.step_deg), lo, hi)


def make_schedule(config: GraspConfig, plan: GraspPlan, pile_top_z, tip_below_wrist_m: float,
                  rim_z: float) -> Schedule:
    """Heights and phase ends of one grasp, given its pile's top (m)."""
    tick = config.control_tick_s
    hover_z = pile_top_z + tip_below_wrist_m + 0.01  # fingertips just clear of the pile
    # the palm is aimed `depth` below the pile's top; the bounded wrist force stops it on the pile
    goal_z = jp.minimum(pile_top_z - plan.depth_m + bh.PALM_FACE_BELOW_WRIST_M, hover_z)
    lift_z = rim_z + config.lift_height_m + bh.DW_M
    t_descend = jp.maximum(jp.ceil((hover_z - goal_z) / (config.descend_speed_m_s * tick)).astype(jp.int32)
                           + DESCEND_SETTLE_TICKS - config.close_lead_ticks, 0)
    t_close_end = t_descend + plan.stop_tick
    t_lift_end = t_close_end + jp.ceil((lift_z - goal_z) / (config.lift_speed_m_s * tick)).astype(jp.int32)
    t_end = t_lift_end + int(round(config.hold_s / tick))
    return Schedule(hover_z, goal_z, lift_z, t_descend, t_close_end, t_lift_end, t_end)


def max_ticks(config: GraspConfig, tip_below_wrist_m: float, rim_z: float, pile_tops_z) -> int:
    """The largest t_end any grasp of the scene can have (for a fixed-length scan): the schedule
    itself at the deepest aim and the latest stop, on every pile (the lowest top lifts longest)."""
    tops = np.asarray(pile_tops_z, np.float64)
    n = len(tops)
    worst = GraspPlan(*(np.zeros(n) for _ in GraspPlan._fields))._replace(
        depth_m=np.full(n, config.depth_range_m[1]), stop_tick=np.full(n, config.stop_ticks[1], np.int32))
    t_end = make_schedule(config, worst, tops, tip_below_wrist_m, rim_z).t_end
    return int(np.max(t_end)) + 1  # + 1: the grasps' own schedules are float32, whose ceil may round up once


def tick_controls(config: GraspConfig, key, plan: GraspPlan, schedule: Schedule, tick, finger_target):
    """Controls of one grasp at `tick`: (wrist target x, y, z, yaw; spread; new finger targets)."""
    tick_s = config.control_tick_s
    descend_z = jp.maximum(schedule.goal_z, schedule.hover_z - config.descend_speed_m_s * tick_s * (tick + 1))
    lift_z = jp.minimum(schedule.lift_z,
                        schedule.goal_z + config.lift_speed_m_s * tick_s * (tick - schedule.t_close_end + 1))
    z = jp.where(tick < schedule.t_close_end, descend_z, lift_z)  # descend_z holds at the goal once there
    closing = (tick >= schedule.t_descend) & (tick < schedule.t_close_end)
    stepped = walk_step(config, key, tick - schedule.t_descend, finger_target)
    finger_target = jp.where(closing, stepped, finger_target)
    dx, dy = wiggle_offset(config, tick)
    stirring = tick < schedule.t_close_end
    wrist = jp.stack([plan.x_m + jp.where(stirring, dx, 0.0), plan.y_m + jp.where(stirring, dy, 0.0), z, plan.yaw_rad])
    return wrist, plan.spread_rad, finger_target


def wiggle_offset(config: GraspConfig, tick):
    """(dx, dy) of the wrist target on a circle of radius wiggle_m, one turn per wiggle_period_s; the
    radius grows over the first turn so the target does not jump. A stir lets a jammed pile flow."""
    t_s = config.control_tick_s * (tick + 1)
    radius = config.wiggle_m * jp.minimum(1.0, t_s / config.wiggle_period_s)
    phase = 2 * jp.pi * t_s / config.wiggle_period_s
    return radius * jp.cos(phase), radius * jp.sin(phase)


def outcome_decided(config: GraspConfig, t_close_end, ticks_done, hand_bottom_z, objects_top_z, objects_speed):
    """Whether a lifting grasp can end now: the hand is clear above every object and none moves,
    so nothing can be held any more and the outcome (none held) cannot change. Inputs come from
    scene_state.clearance (objects by bounding sphere, so the test errs towards going on)."""
    return (config.early_end & (ticks_done > t_close_end)
            & (hand_bottom_z > objects_top_z + CLEAR_MARGIN_M) & (objects_speed < RESTING_SPEED_M_S))
