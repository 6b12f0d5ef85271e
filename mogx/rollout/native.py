"""The `native` backend: MuJoCo C on all CPU threads through mujoco.batch.

A persistent batch of slots, stepped one control tick at a time; between ticks
the shared JAX policy runs for the whole batch. A slot whose grasp has ended is
evaluated and refilled with the next grasp, so no thread idles on finished
grasps. Every grasp is reset before it starts, and mujoco.batch is bit-identical
to one MjData per simulation, so a grasp's outcome does not depend on its slot.
"""

import mujoco
import mujoco.batch
import numpy as np

from mogx.rollout import policy
from mogx.rollout.evaluate import evaluate
from mogx.rollout.scene_state import clearance, diverged


def run(engine, planned, batch_size: int, nthread: int = 0, on_done=None) -> list[dict]:
    """Runs the planned grasps (engine.plan's keys, plan, schedule); one record each, in order."""
    model, layout, config = engine.model, engine.layout, engine.config
    keys, plan, schedule = planned
    n = len(keys)
    slots = min(batch_size, n)
    batch = mujoco.batch.Batch(model, slots, nthread, persistent=True)
    qpos, qvel, ctrl, qacc, geom_xpos, geom_xmat = (
        batch.bind(f) for f in ("qpos", "qvel", "ctrl", "qacc", "geom_xpos", "geom_xmat"))
    warnings = batch.warning

    grasp_of_slot = np.full(slots, -1)  # index into grasp_ids
    tick = np.zeros(slots, np.int32)
    target = np.zeros((slots, 3))
    joints_before = np.zeros((slots, len(layout.hand_qpos)))
    bad = np.zeros(slots, bool)
    records: list[dict | None] = [None] * n
    next_grasp = 0
    # per-slot copies of the plan and schedule, fixed-shape for the jitted policy
    slot_keys = np.zeros((slots,) + keys.shape[1:], keys.dtype)
    slot_plan = {f: np.zeros(slots, v.dtype) for f, v in plan.items()}
    slot_sched = {f: np.zeros(slots, v.dtype) for f, v in schedule.items()}

    def start(slot):
        nonlocal next_grasp
        g = next_grasp
        next_grasp += 1
        grasp_of_slot[slot] = g
        slot_keys[slot] = keys[g]
        for f in slot_plan:
            slot_plan[f][slot] = plan[f][g]
        for f in slot_sched:
            slot_sched[f][slot] = schedule[f][g]
        q0, c0 = engine.initial_state(g, plan, schedule)
        batch.reset(ids=[slot], stage=mujoco.mjtStage.mjSTAGE_NONE.value)
        qpos[slot], ctrl[slot], qvel[slot] = q0, c0, 0.0
        tick[slot], target[slot], bad[slot] = 0, config.preshape_rad, False

    for slot in range(slots):
        start(slot)
    while (grasp_of_slot >= 0).any():
        active = np.flatnonzero(grasp_of_slot >= 0)
        wrist, spread, new_target = engine.controls(slot_keys, slot_plan, slot_sched, tick, target)
        target[active] = new_target[active]
        rows = ctrl[active]
        rows[:, layout.wrist_ctrl] = wrist[active]
        rows[:, layout.finger_ctrl] = new_target[active]
        rows[:, layout.spread_ctrl] = spread[active]
        ctrl[active] = rows
        try:
            batch.step(ids=active, nstep=config.substeps)
        except mujoco.batch.SimulationError as error:  # the others ran on
            bad[error.ids] = True
        tick[active] += 1
        bad[active] |= diverged(qpos[active], qvel[active], qacc[active]) | (warnings[active, :, 0].sum(1) > 0)
        closing_done = active[tick[active] == slot_sched["t_close_end"][active]]
        joints_before[closing_done] = qpos[closing_done][:, layout.hand_qpos]
        over = (tick >= slot_sched["t_end"]) | bad
        lifting = active[tick[active] > slot_sched["t_close_end"][active]] if config.early_end else active[:0]
        if len(lifting):  # the clearance matters only once the closing is over
            over[lifting] |= policy.outcome_decided(
                config, slot_sched["t_close_end"][lifting], tick[lifting],
                *clearance(layout, model, geom_xpos[lifting][..., 2], geom_xmat[lifting], qvel[lifting]))
        finished = active[over[active]]
        for slot in finished:
            g = grasp_of_slot[slot]
            record = engine.empty_outcome()  # what a diverged grasp keeps
            record.update(diverged=bool(bad[slot]), joint_angles=joints_before[slot].copy(), n_ticks=int(tick[slot]),
                          finger_target_final=target[slot].copy())
            data = None
            if not bad[slot]:
                data = batch.get_data(int(slot))
                mujoco.mj_forward(model, data)
                record.update(evaluate(model, data, layout, config, engine.pile_outside[plan["pile"][g]]))
            records[g] = record
            grasp_of_slot[slot] = -1
            if on_done is not None:
                on_done(record, data)
            if next_grasp < n:
                start(slot)
    return records
