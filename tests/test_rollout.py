"""The grasp engine: random-walk statistics, determinism, evaluation, divergence, replay."""

import copy
import dataclasses

import jax
import jax.numpy as jp
import mujoco
import numpy as np
import pytest

import golden
from mogx.models.hands.barrett import barrett_constants as bh
from mogx.models.scene import SceneConfig
from mogx.rollout import policy
from mogx.rollout.config import GraspConfig
from mogx.rollout.engine import GraspEngine, resolve_backend
from mogx.rollout.evaluate import evaluate
from mogx.rollout.scene_state import set_hand_pose

# A small, short scene: few objects, short closing and hold, so the suite stays fast.
SMALL_SCENE = SceneConfig(kind="sphere", size="large", n_objects=12)
SHORT = GraspConfig(stop_ticks=(5, 12), hold_s=0.12, n_piles=2, lift_height_m=0.06)


@pytest.fixture(scope="module")
def engine():
    return GraspEngine(SMALL_SCENE, SHORT, seed=7, backend="native", batch_size=4)


def test_random_walk_step_frequencies():
    config = GraspConfig()
    keys = policy.grasp_keys(0, np.arange(200))
    start = jp.full(3, 1.2)  # mid-range: no clipping
    steps = jax.vmap(lambda k: jax.vmap(lambda t: policy.walk_step(policy.params(config), k, t, start) - start)(jp.arange(50)))(keys)
    steps = np.round(np.asarray(steps) / np.deg2rad(3.0)).ravel()
    n = steps.size  # 30,000 draws
    for value, p in ((1, 0.7), (-1, 0.1), (0, 0.2)):
        tolerance = 5 * np.sqrt(p * (1 - p) / n)  # five standard errors of a binomial frequency
        assert abs((steps == value).mean() - p) < tolerance


def test_walk_stays_in_joint_range():
    config = GraspConfig(p_flex=1.0, q_extend=0.0)
    key = policy.grasp_keys(0, [0])[0]
    target = jp.full(3, 2.40)
    for t in range(5):
        target = policy.walk_step(policy.params(config), key, t, target)
    np.testing.assert_allclose(target, bh.PROXIMAL_RANGE_RAD[1])


def test_stop_distributions_respect_their_bounds():
    for stop in ("uniform", "geometric"):
        config = GraspConfig(stop=stop, stop_ticks=(10, 40))
        keys = policy.grasp_keys(3, np.arange(2000))
        ticks = np.asarray(jax.vmap(lambda k: policy.sample_plan(policy.params(config), k).stop_tick)(keys))
        assert ticks.min() >= 10 and ticks.max() <= 40
        if stop == "uniform":
            assert abs(ticks.mean() - 25) < 1.0


def test_plan_depends_only_on_seed_and_grasp_id(engine):
    """Also across planning blocks: grasp 7 is the 3rd of one call and the 66th of another."""
    a = engine.plan([5, 6, 7])
    b = engine.plan(list(range(100, 165)) + [7, 1])
    for columns_a, columns_b in ((a.plan, b.plan), (a.schedule, b.schedule)):
        for f in columns_a:
            assert columns_a[f][2] == columns_b[f][65], f
    np.testing.assert_array_equal(a.wrist[2], b.wrist[65])
    np.testing.assert_array_equal(a.fingers[2], b.fingers[65])
    other_seed = copy.copy(engine)
    other_seed.seed = 8
    assert other_seed.plan([7]).plan["x_m"][0] != a.plan["x_m"][2]


def test_planned_controls_are_the_policy_tick_by_tick(engine):
    """The controls planned with the grasp are what policy.tick_controls, compiled, gives at each
    tick (as the backends once called it), the finger targets carried on from the preshape, and the
    backend drives the spread at the plan's angle."""
    grasps = engine.plan([3, 4])
    p, tick_controls = policy.params(engine.config), jax.jit(policy.tick_controls)
    for g in range(2):
        key = jp.asarray(grasps.keys[g])
        plan = policy.GraspPlan(**{f: jp.asarray(v[g]) for f, v in grasps.plan.items()})
        schedule = policy.Schedule(**{f: jp.asarray(v[g]) for f, v in grasps.schedule.items()})
        target = jp.full(3, engine.config.preshape_rad)
        for tick in range(int(grasps.schedule["t_end"][g])):
            wrist, target = tick_controls(p, key, plan, schedule, tick, target)
            np.testing.assert_array_equal(grasps.wrist[g, tick], wrist)
            np.testing.assert_array_equal(grasps.fingers[g, tick], target)
    assert grasps.wrist.shape[1] >= engine.n_ticks
    # the backend drives the spread at the plan's angle
    row, data = engine.replay(3, with_data=True)
    assert data.ctrl[engine.layout.opposition_ctrl[0]] == row["spread_rad"] == grasps.plan["spread_rad"][0]


def _assert_rows_equal(a: dict, i: int, b: dict, j: int):
    for field in a:
        np.testing.assert_array_equal(np.asarray(a[field][i]), np.asarray(b[field][j]), err_msg=field)


def test_native_outcomes_do_not_depend_on_batch(engine):
    ids = np.arange(6)
    by_four = engine.run(ids)
    other = GraspEngine(SMALL_SCENE, SHORT, seed=7, backend="native", batch_size=6)
    reordered = other.run(ids[::-1])
    for i in ids:
        _assert_rows_equal(by_four, i, reordered, len(ids) - 1 - i)
    assert not by_four["diverged"].any()


def test_sleeping_outcomes_do_not_depend_on_batch():
    """With sleeping islands on, a reused slot must not carry its last grasp's sleeping trees."""
    scene = dataclasses.replace(SMALL_SCENE, sleep_tolerance=0.01)
    ids = np.arange(5)
    by_two = GraspEngine(scene, SHORT, seed=7, backend="native", batch_size=2)
    assert by_two.model.opt.enableflags & mujoco.mjtEnableBit.mjENBL_SLEEP
    a = by_two.run(ids)
    b = GraspEngine(scene, SHORT, seed=7, backend="native", batch_size=5).run(ids[::-1])
    for i in ids:
        _assert_rows_equal(a, i, b, len(ids) - 1 - i)


def test_early_end_changes_no_outcome():
    """Ending a grasp once nothing can be held saves ticks of empty grasps only: the same ids
    run to their t_end give the same held sets and thrown counts, and holding grasps run in full.
    (The default routine on 50 large cubes: grasps 0-7 hold 0 to 2.)"""
    scene, ids = SceneConfig("cuboid", "large"), np.arange(8)
    early = GraspEngine(scene, GraspConfig(), seed=0, backend="native", batch_size=8).run(ids)
    full = GraspEngine(scene, GraspConfig(early_end=False), seed=0, backend="native", batch_size=8).run(ids)
    for field in ("held_mask", "held_count", "thrown_count"):
        np.testing.assert_array_equal(early[field], full[field], err_msg=field)
    np.testing.assert_array_equal(full["n_ticks"], full["t_end"])
    holding = early["held_count"] > 0
    assert holding.any() and (~holding).any(), early["held_count"]
    np.testing.assert_array_equal(early["n_ticks"][holding], early["t_end"][holding])
    assert (early["n_ticks"][~holding] < early["t_end"][~holding]).any()


def test_outcome_is_decided_only_when_the_hand_is_clear_and_nothing_moves():
    config, t_close_end = GraspConfig(), np.array([40])
    decided = lambda ticks, bottom, top, speed: bool(policy.outcome_decided(
        config.early_end, t_close_end, np.array([ticks]), np.array([bottom]), np.array([top]), np.array([speed]))[0])
    assert decided(45, 0.20, 0.15, 0.0)
    assert not decided(40, 0.20, 0.15, 0.0), "still closing"
    assert not decided(45, 0.155, 0.15, 0.0), "an object within the margin below the hand"
    assert not decided(45, 0.20, 0.15, 0.1), "an object in flight"
    assert not policy.outcome_decided(False, t_close_end, np.array([45]),
                                      np.array([0.2]), np.array([0.15]), np.array([0.0]))[0]


def test_replay_reproduces_the_held_set(engine):
    rows = engine.run([3, 11])
    again = engine.replay(11)
    np.testing.assert_array_equal(again["held_mask"], rows["held_mask"][1])
    np.testing.assert_array_equal(again["joint_angles"], rows["joint_angles"][1])


def test_forced_divergence_is_flagged_and_the_batch_goes_on(engine, monkeypatch):
    original = engine.initial_state

    def poisoned(g, plan, schedule):
        qpos, ctrl = original(g, plan, schedule)
        if g == 1:  # the second grasp of the call starts exploding
            qpos[engine.layout.object_qpos.start + 2] = 1e12
        return qpos, ctrl

    monkeypatch.setattr(engine, "initial_state", poisoned)
    rows = engine.run([20, 21, 22])
    assert rows["diverged"].tolist() == [False, True, False]
    assert not rows["success"][1] and rows["held_count"][1] == 0
    monkeypatch.undo()
    clean = engine.run([20, 22])
    _assert_rows_equal({k: v[[0, 2]] for k, v in rows.items() if k != "grasp_id"}, 0,
                       {k: v for k, v in clean.items() if k != "grasp_id"}, 0)


# --- held-object evaluation on hand-built states -------------------------------------------
def _hand_built(engine, object_positions, object_velocity=None, hand_z=0.45, outside_at_start=None):
    model, layout = engine.model, engine.layout
    data = mujoco.MjData(model)
    data.qpos[:] = engine.piles[0]
    set_hand_pose(layout, data.qpos, 0.0, 0.0, hand_z, 0.0, 0.0, 1.2)
    obj = data.qpos[layout.object_qpos].reshape(-1, 7)
    for i, p in object_positions.items():
        obj[i, :3] = p
        obj[i, 3:] = (1, 0, 0, 0)
    data.qpos[layout.object_qpos] = obj.ravel()
    data.qvel[:] = 0.0
    for i, v in (object_velocity or {}).items():
        data.qvel[layout.object_dof.start + 6 * i: layout.object_dof.start + 6 * i + 3] = v
    mujoco.mj_forward(model, data)
    return evaluate(model, data, layout, engine.config, outside_at_start)


def test_objects_left_in_the_bin_are_not_held(engine):
    result = _hand_built(engine, {})
    assert result["held_count"] == 0 and not result["success"] and result["thrown_count"] == 0


def test_objects_on_the_floor_outside_the_bin_are_thrown_out(engine):
    result = _hand_built(engine, {0: (0.25, 0.0, 0.017), 1: (-0.1, -0.3, 0.017)})
    assert result["thrown_count"] == 2 and result["held_count"] == 0


def test_an_object_outside_the_bin_from_the_start_is_not_thrown_out(engine):
    """A settled pile can leave an object on a wall's top; grasps from it did not throw it."""
    outside_at_start = np.zeros(engine.layout.n_objects, bool)
    outside_at_start[1] = True
    result = _hand_built(engine, {0: (0.25, 0.0, 0.017), 1: (-0.1, -0.3, 0.017)}, outside_at_start=outside_at_start)
    assert result["thrown_count"] == 1
    np.testing.assert_array_equal(engine.pile_outside, np.zeros((len(engine.piles), engine.layout.n_objects), bool))


def test_a_pile_that_starts_with_an_object_outside_the_bin_throws_nothing(monkeypatch):
    """Through the engine: piles whose object 0 lies on the floor beside the bin from the start;
    it ends outside the bin, untouched, and the grasp is not said to have thrown it."""
    from mogx.rollout import engine as engine_module

    real_settled_piles = engine_module.settled_piles

    def piles_with_one_outside(model, scene, seeds):
        piles = real_settled_piles(model, scene, seeds)
        first = model.jnt_qposadr[model.joint("obj_000_free").id]
        piles[:, first: first + 3] = (0.3, 0.0, 0.017)  # on the floor, 14 cm beyond the wall
        return piles

    monkeypatch.setattr(engine_module, "settled_piles", piles_with_one_outside)
    outside = GraspEngine(SMALL_SCENE, SHORT, seed=7, backend="native", batch_size=2)
    assert outside.pile_outside[:, 0].all() and not outside.pile_outside[:, 1:].any()
    final = []
    rows = outside.run([0, 1], on_done=lambda record, data: final.append(data.xpos[outside.layout.object_bodies[0]].copy()))
    assert all(abs(pos[0]) > outside.layout.bin_half_inner_m for pos in final)
    np.testing.assert_array_equal(rows["thrown_count"], [0, 0])


def test_objects_against_the_palm_are_held_with_palm_contact(engine):
    palm_face_z = 0.45 - bh.PALM_FACE_BELOW_WRIST_M
    radius = 0.016
    # object 1 hangs below object 0, touching it only: the hand carries it through object 0
    result = _hand_built(engine, {0: (0.0, 0.0, palm_face_z - radius + 0.001),
                                  1: (0.0, 0.0, palm_face_z - 3 * radius + 0.002)})
    assert result["held_mask"][:2].tolist() == [True, True] and result["held_count"] == 2 and result["success"]
    assert result["contact_parts"][0, 0]  # part 0: the palm
    assert not result["contact_parts"][1].any() and result["held_contacts"][0, 1]
    np.testing.assert_allclose(result["held_pose_palm"][0, :3], [0, 0, bh.PALM_FACE_BELOW_WRIST_M + radius - 0.001], atol=1e-6)


def test_a_heap_above_the_rim_that_the_hand_does_not_touch_is_not_held(engine):
    """Two objects stacked above the rim, at rest, under the lifted hand but 5 cm clear of it:
    in the air, near the palm and still, yet nothing of the hand holds them."""
    palm_face_z = 0.45 - bh.PALM_FACE_BELOW_WRIST_M
    radius = 0.016
    low_z = palm_face_z - 0.05 - 3 * radius
    assert low_z - radius > engine.layout.rim_z + engine.config.held_margin_m
    result = _hand_built(engine, {0: (0.0, 0.0, low_z), 1: (0.0, 0.0, low_z + 2 * radius - 0.001)})
    assert result["held_count"] == 0 and not result["success"]


def test_falling_or_far_objects_are_not_held(engine):
    result = _hand_built(engine, {0: (0.0, 0.0, 0.30), 1: (0.4, 0.4, 0.30)}, object_velocity={0: (0, 0, -1.5)})
    assert result["held_count"] == 0


# --- the MJX backends ------------------------------------------------------------------------
TINY_SCENE = SceneConfig(kind="sphere", size="large", n_objects=3)
TINY = dataclasses.replace(SHORT, stop_ticks=(3, 6), hold_s=0.04)


@pytest.fixture(scope="module")
def tiny_native_rows():
    """Grasps 0-3 on the tiny scene, run once on native for every MJX backend to compare with."""
    return GraspEngine(TINY_SCENE, TINY, seed=1, backend="native", batch_size=4).run(np.arange(4))


@pytest.mark.parametrize("backend,median_rad", [("mjx", 0.025), ("mjx-warp", 0.002)])
def test_mjx_gives_identical_controls_and_close_outcomes(tiny_native_rows, backend, median_rad):
    """Same grasps, two physics engines (float32 MJX, float64 C). MJX-Warp runs MuJoCo's own
    algorithms with dynamic contacts, so it is held closer to C (measured median 0.0005 rad).
    MJX-JAX: median 0.017 rad on the finger drive of 2026-12-15, 63a3519 (0.008 on the old, a quarter as
    strong): a finger pressing an object at 2.2 N m through the TorqueSwitch's slip clutch parts
    from C's by up to 0.03 rad in 1 s, against 0.01 at 0.6 N m (docs/journal.md, "MJX")."""
    a = tiny_native_rows
    b = GraspEngine(TINY_SCENE, TINY, seed=1, backend=backend, batch_size=4).run(np.arange(4))
    for field in ("x_m", "y_m", "yaw_rad", "spread_rad", "depth_m", "pile", "stop_tick", "t_end",
                  "finger_target_final", "n_ticks"):
        np.testing.assert_array_equal(a[field], b[field], err_msg=field)
    assert not b["diverged"].any()
    # contact-rich motion is chaotic: ask that most joint readings end within 0.05 rad of MuJoCo C's
    for field in ("joint_angles", "joint_angles_lifted"):
        close = np.abs(a[field] - b[field]) < 0.05
        assert close.mean() >= 0.75, (field, a[field], b[field])
    assert np.median(np.abs(a["joint_angles"] - b["joint_angles"])) < median_rad
    golden.check(f"tiny_{backend}", b)


def test_tiny_native_rows_are_the_recorded_ones(tiny_native_rows):
    golden.check("tiny_native", tiny_native_rows)


def test_mjx_warp_sizes_cover_the_piles_contacts():
    from mogx.rollout import mjx_backend

    engine = GraspEngine(SMALL_SCENE, SHORT, seed=7, backend="native")
    data = mujoco.MjData(engine.model)
    data.qpos[:] = engine.piles[0]
    mujoco.mj_forward(engine.model, data)
    contacts, rows = mjx_backend.warp_sizes(engine.model, engine.piles)
    assert contacts >= 2 * data.ncon + mjx_backend.WARP_EXTRA_CONTACTS and rows >= 2 * data.nefc
    # condim 6 spheres on pyramidal cones: 10 rows a contact (MuJoCo's docs, "Contact")
    assert mjx_backend._rows_per_contact(engine.model) == 10


def test_mjx_warp_flags_a_world_that_overflows_its_contacts(monkeypatch):
    """Contact slots sized below what the pile needs: MuJoCo Warp drops contacts, and the grasp
    must come back flagged (never a success), not as a silently wrong outcome."""
    from mogx.rollout import mjx_backend

    # three objects resting on the floor need at least 3 contacts
    monkeypatch.setattr(mjx_backend, "warp_sizes", lambda model, piles: (1, 4))
    rows = GraspEngine(TINY_SCENE, TINY, seed=1, backend="mjx-warp", batch_size=2).run(np.arange(2))
    assert rows["diverged"].all() and not rows["success"].any()


def test_mjx_warp_without_warp_is_refused_naming_the_package(monkeypatch):
    monkeypatch.setitem(__import__("sys").modules, "warp", None)  # find_spec now reports it missing
    with pytest.raises(ValueError, match=r"warp-lang.*valid backends without it: auto, native, mjx$"):
        resolve_backend("mjx-warp")


def test_backend_names():
    assert resolve_backend("auto") == ("mjx" if jax.default_backend() != "cpu" else "native")
    with pytest.raises(ValueError, match="valid backends: auto, native, mjx, mjx-warp"):
        resolve_backend("cuda")


@pytest.mark.parametrize("kwargs,field", [
    (dict(p_flex=1.2), "p_flex"), (dict(q_extend=0.5), "q_extend"), (dict(timestep_s=0), "timestep_s"),
    (dict(control_tick_s=0.041), "control_tick_s"), (dict(stop="poisson"), "stop"),
    (dict(stop_ticks=(20, 10)), "stop_ticks"), (dict(spread_range_rad=(0, 4)), "spread_range_rad"),
    (dict(hold_s=-1), "hold_s"), (dict(n_piles=0), "n_piles"), (dict(step_deg=0), "step_deg"),
    (dict(early_end=1), "early_end"),
])
def test_bad_grasp_config_names_the_field(kwargs, field):
    with pytest.raises(ValueError, match=f"GraspConfig.{field}"):
        GraspConfig(**kwargs)


def test_max_ticks_bounds_every_grasps_schedule(engine):
    """The mjx scan's length must cover the longest grasp, also for aims below the pile (a deep,
    fast descent and a slow lift make the lift the longest part)."""
    config = dataclasses.replace(SHORT, depth_range_m=(0.2, 0.2), descend_speed_m_s=0.3, lift_speed_m_s=0.15)
    layout, tops = engine.layout, jp.asarray(engine.pile_top)
    p, lift_z = policy.params(config), policy.lift_z_m(config, layout.rim_z)
    plans = jax.vmap(lambda k: policy.sample_plan(p, k))(policy.grasp_keys(0, np.arange(64)))
    schedule = jax.vmap(lambda plan: policy.make_schedule(p, plan, tops[plan.pile], policy.hover_above_top_m(layout.tip_below_wrist_m),
                                                          lift_z))(plans)
    bound = policy.max_ticks(config, layout.tip_below_wrist_m, layout.rim_z, engine.pile_top)
    assert int(schedule.t_end.max()) <= bound <= int(schedule.t_end.max()) + config.stop_ticks[1]


def test_config_json_round_trip():
    config = GraspConfig(stop="geometric", x_range_m=(0.01, 0.01))
    assert GraspConfig.from_json(config.to_json()) == config


def test_default_routine_picks_several_large_spheres():
    """Regression guard for the grasp itself: on the defaults, grasps 0-7 of seed 0 on a pile
    of 50 large spheres (measured: ids 1-4 hold two or three) pick objects, and some pick two or more."""
    engine = GraspEngine(SceneConfig("sphere", "large"), GraspConfig(), seed=0, backend="native", batch_size=8)
    rows = engine.run(np.arange(8))
    assert not rows["diverged"].any()
    assert rows["success"].sum() >= 1 and (rows["held_count"] >= 1).sum() >= 3
    assert (rows["held_mask"].sum(axis=1) == rows["held_count"]).all()
