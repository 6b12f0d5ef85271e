"""Named settings (mogx.rollout.settings) and the approach levers they reach (policy)."""

import dataclasses
import json

import jax
import jax.numpy as jp
import numpy as np
import pytest

from mogx.models.scene import BinConfig, SceneConfig
from mogx.rollout import policy
from mogx.rollout.config import GraspConfig
from mogx.rollout.settings import apply_settings, parse_settings, setting_names


def test_settings_reach_grasp_scene_and_bin_fields():
    settings = parse_settings(["spread_range_rad=0,0.5", "n_objects=40", "bin.inner_m=0.26", "size_m=0.04",
                               "early_end=false", "stop_ticks=10,30", "object_friction=none"])
    grasp, scene = apply_settings(GraspConfig(timestep_s=0.004), SceneConfig("cuboid", "large"), settings)
    assert grasp == dataclasses.replace(GraspConfig(timestep_s=0.004), spread_range_rad=(0.0, 0.5), early_end=False,
                                        stop_ticks=(10, 30))
    assert scene == SceneConfig("cuboid", "large", n_objects=40, bin=BinConfig(inner_m=0.26), size_m=0.04,
                                timestep_s=0.004)  # the grasp's timestep sets the scene's
    assert isinstance(settings["stop_ticks"][0], int) and isinstance(settings["n_objects"], int)


def test_settings_read_back_from_json_give_the_same_configs():
    settings = parse_settings(["x_range_m=-0.01,0.01", "bin.slope_deg=10", "hand_friction=1.2"])
    again = json.loads(json.dumps(settings))  # as run.json holds them: intervals become lists
    assert apply_settings(GraspConfig(), SceneConfig(), again) == apply_settings(GraspConfig(), SceneConfig(), settings)


@pytest.mark.parametrize("text, named", [
    ("spread=0.5", "unknown setting 'spread'"),
    ("kind=cone", "unknown setting 'kind'"),  # a stream's kind is not a setting
    ("n_objects=many", "n_objects='many': expected an integer"),
    ("spread_range_rad=0.5", "expected 2 comma-separated numbers"),
    ("early_end=yes", "expected true or false"),
    ("n_objects", "must be NAME=VALUE"),
])
def test_a_bad_setting_names_itself_and_the_valid_choices(text, named):
    with pytest.raises(ValueError, match=named) as error:
        parse_settings([text])
    if "unknown" in named or "NAME=VALUE" in named:
        assert all(name in str(error.value) for name in ("spread_range_rad", "n_objects", "bin.inner_m"))


def test_an_out_of_range_value_is_refused_by_its_config():
    with pytest.raises(ValueError, match="n_objects must be an integer in"):
        apply_settings(GraspConfig(), SceneConfig(), parse_settings(["n_objects=500"]))
    with pytest.raises(ValueError, match="size_m applies to the basic shapes only"):
        apply_settings(GraspConfig(), SceneConfig("coin", "real"), parse_settings(["size_m=0.03"]))


def test_every_name_is_a_valid_setting():
    defaults = {**dataclasses.asdict(GraspConfig()), **dataclasses.asdict(SceneConfig()),
                "bin": dataclasses.asdict(SceneConfig().bin_config)}
    # a bin.FIELD setting makes the bin explicit: compare the bin the scene uses
    with_bin = lambda configs: (configs[0], dataclasses.replace(configs[1], bin=configs[1].bin_config))
    for name in setting_names():
        field = name.removeprefix("bin.")
        value = defaults["bin"][field] if name.startswith("bin.") else defaults[name]
        text = "none" if value is None else ",".join(map(str, value)) if isinstance(value, tuple) else str(value)
        assert with_bin(apply_settings(GraspConfig(), SceneConfig(), parse_settings([f"{name}={text}"]))) == \
            with_bin(apply_settings(GraspConfig(), SceneConfig(), {}))


# --- the approach levers -----------------------------------------------------------------------
def _wrist_targets(config: GraspConfig, n_ticks: int = 80):
    """The wrist targets of grasp 3 tick by tick (a pile top at 0.12 m), and its schedule."""
    key, p = policy.grasp_keys(0, [3])[0], policy.params(config)
    plan = policy.sample_plan(p, key)
    schedule = policy.make_schedule(p, plan, jp.asarray(0.12), policy.hover_above_top_m(0.18),
                                    policy.lift_z_m(config, 0.09))
    wrist, _ = policy.control_table(p, key, plan, schedule, n_ticks)
    return np.asarray(wrist), schedule


def test_close_lead_starts_the_walk_earlier_and_leaves_the_descent_alone():
    base, lead = GraspConfig(), GraspConfig(close_lead_ticks=10)
    wrist_base, sched_base = _wrist_targets(base)
    wrist_lead, sched_lead = _wrist_targets(lead)
    assert int(sched_base.t_descend) - int(sched_lead.t_descend) == 10
    assert int(sched_base.t_close_end) - int(sched_lead.t_close_end) == 10  # the same number of closing ticks
    end = int(sched_lead.t_close_end)  # up to the earlier lift the wrist targets are the same descent
    np.testing.assert_array_equal(wrist_base[:end], wrist_lead[:end])
    with pytest.raises(ValueError, match="close_lead_ticks"):
        GraspConfig(close_lead_ticks=25)  # the closing would end before the descent


def test_wiggle_circles_the_wrist_target_without_a_jump():
    config = GraspConfig(wiggle_m=0.01, wiggle_period_s=0.4)
    offsets = np.array(jax.vmap(lambda t: jp.stack(policy.wiggle_offset(policy.params(config), t)))(jp.arange(60)))
    radius = np.hypot(offsets[:, 0], offsets[:, 1])
    assert radius[0] < 0.002 and radius.max() <= 0.01 + 1e-7  # grows from the aim, never past wiggle_m
    np.testing.assert_allclose(radius[10:], 0.01, atol=1e-6)  # a full circle once the first turn is done
    assert np.abs(np.diff(offsets, axis=0)).max() < 2 * np.pi * 0.01 * config.control_tick_s / 0.4 + 1e-6
    wrist, schedule = _wrist_targets(config)
    plain, _ = _wrist_targets(GraspConfig())
    lifting = slice(int(schedule.t_close_end), None)
    np.testing.assert_array_equal(wrist[lifting], plain[lifting])  # the lift goes straight up
    assert np.abs(wrist[: int(schedule.t_close_end), :2] - plain[: int(schedule.t_close_end), :2]).max() > 0.009


def test_a_bin_setting_changes_the_sizes_own_bin():
    from mogx.models.scene import size_bin

    _, small = apply_settings(GraspConfig(), SceneConfig("cuboid", "small"), parse_settings(["bin.wall_height_m=0.12"]))
    assert small.bin_config == dataclasses.replace(size_bin("small"), wall_height_m=0.12) != size_bin("large")
    _, plain = apply_settings(GraspConfig(), SceneConfig("cuboid", "small"), {})
    assert plain.bin is None and plain.bin_config == size_bin("small")


def test_a_kind_with_a_bin_of_its_own_gets_it_and_a_bin_setting_changes_that_one():
    from mogx.models.kinds import KIND_TUNING
    from mogx.models.scene import BINS, SMALL_BIN, size_bin
    from mogx.rollout.settings import kind_configs

    assert {row.bin for row in KIND_TUNING.values()} - {None} <= set(BINS)
    assert kind_configs("bolt", "real")[1].bin_config == SMALL_BIN == SceneConfig("bolt", "real").bin_config
    assert SMALL_BIN != size_bin("real")
    _, bolt = kind_configs("bolt", "real", {"bin.wall_height_m": 0.12})
    assert bolt.bin_config == dataclasses.replace(SMALL_BIN, wall_height_m=0.12)


def test_a_named_bin_as_settings_is_that_bin_whatever_the_kinds_own():
    from mogx.models.scene import BINS, bin_settings

    for kind, size in (("cuboid", "small"), ("cone", "large"), ("coin", "real")):  # the size's, the kind's own
        _, scene = apply_settings(GraspConfig(), SceneConfig(kind, size), bin_settings("heap"))
        assert scene.bin_config == BINS["heap"], (kind, size)
    # a heap: a steeper floor and a narrower bin than any bin the Barrett's kinds use, its rim above the slope
    assert BINS["heap"].slope_deg > max(BINS[n].slope_deg for n in ("large", "small", "bowl", "coin_bowl"))
    assert BINS["heap"].rim_above_slope_m > 0.05


def test_a_hands_kind_rows_are_left_out_on_request_and_its_own_settings_stay():
    from mogx.models import hands
    from mogx.rollout.settings import kind_configs

    shadow = hands.hand("shadow")
    kind, size = next(iter(shadow.kind_settings))
    own_grasp, own_scene = kind_configs(kind, size, hand="shadow")
    grasp, scene = kind_configs(kind, size, hand="shadow", kind_own=False)
    assert (own_grasp, own_scene) != (grasp, scene)
    assert grasp.preshape_rad == shadow.settings["preshape_rad"] == own_grasp.preshape_rad
    assert scene.bin_config == SceneConfig(kind, size).bin_config


def test_solver_settings_reach_the_compiled_model_and_bad_ones_name_the_choices():
    import mujoco

    from mogx.models.scene import compile_scene
    from mogx.rollout.engine import GraspEngine

    _, scene = apply_settings(GraspConfig(), SceneConfig("sphere", "large", 4), parse_settings(
        ["solver=cg", "cone=elliptic", "solver_iterations=20", "ls_iterations=10", "tolerance=1e-6", "object_condim=4",
         "hand_condim=6", "bin_condim=none", "sleep_tolerance=0.05"]))
    model = compile_scene(scene)
    assert model.opt.enableflags & mujoco.mjtEnableBit.mjENBL_SLEEP and model.opt.sleep_tolerance == 0.05
    hand = model.geom_contype == model.geom_contype[model.geom("bh_palm_geom").id]
    assert set(model.geom_condim[hand]) == {6}
    assert (model.opt.solver, model.opt.cone) == (mujoco.mjtSolver.mjSOL_CG, mujoco.mjtCone.mjCONE_ELLIPTIC)
    assert (model.opt.iterations, model.opt.ls_iterations, model.opt.tolerance) == (20, 10, 1e-6)
    objects = model.geom_contype == model.geom_contype[model.geom("obj_000_g0").id]
    assert set(model.geom_condim[objects]) == {4}
    bin_geoms = model.geom_contype == model.geom_contype[model.geom("bin_slope0").id]
    assert set(model.geom_condim[bin_geoms]) == {6}  # none: the spheres' own, so they keep rolling resistance
    # the defaults: the pile's contacts slide only; the hand's are the kind's own (round objects roll: 6)
    plain = compile_scene(SceneConfig("sphere", "large", 4))
    assert set(plain.geom_condim[objects]) == set(plain.geom_condim[bin_geoms]) == {3}
    assert set(plain.geom_condim[hand]) == {6} and plain.opt.solver == mujoco.mjtSolver.mjSOL_NEWTON
    assert plain.opt.enableflags & mujoco.mjtEnableBit.mjENBL_SLEEP and plain.opt.timestep == 0.004
    for text, choices in (("solver=lu", "newton, cg, pgs"), ("cone=round", "pyramidal, elliptic"),
                          ("object_condim=5", "None, 1, 3, 4, 6"), ("hand_condim=2", "None, 1, 3, 4, 6"),
                          ("bin_condim=0", "None, 1, 3, 4, 6"),
                          ("sleep_tolerance=0", r"None or in \(0, 1\]")):
        with pytest.raises(ValueError, match=choices):
            apply_settings(GraspConfig(), SceneConfig(), parse_settings([text]))
    with pytest.raises(ValueError, match="native backend only"):
        GraspEngine(SceneConfig("sphere", "large", 4, solver="pgs"), backend="mjx")
    awake = GraspEngine(SceneConfig("sphere", "large", 4, sleep_tolerance=0.01), backend="mjx")
    assert awake.scene.sleep_tolerance is None  # MJX has no sleeping islands
    assert not awake.model.opt.enableflags & mujoco.mjtEnableBit.mjENBL_SLEEP


def test_a_setting_given_twice_needs_one_value():
    assert parse_settings(["n_objects=12", "n_objects=12"]) == {"n_objects": 12}
    with pytest.raises(ValueError, match="n_objects given twice, as 12 and 20"):
        parse_settings(["n_objects=12", "n_objects=20"])


def test_a_kinds_own_settings_reach_its_streams_a_set_overrides_them_and_a_run_replays_as_recorded():
    """mogx.models.kinds gives a kind and size its own routine (the cones' narrow spread) in every run and
    benchmark; a run's --set still wins; and a run's config replays with the kind settings and bins it
    recorded, so that a later change of the tables leaves old data sets replaying as collected."""
    from mogx.collect.command import _parser, _run_config
    from mogx.runspec import stream_configs
    from mogx.models.kinds import KIND_TUNING
    from mogx.rollout.settings import kind_configs

    assert KIND_TUNING[("cone", "large")].settings["spread_range_rad"] == (0.0, 0.5)
    assert kind_configs("cone", "large")[0].spread_range_rad == (0.0, 0.5)
    assert kind_configs("sphere", "large")[0].spread_range_rad == GraspConfig().spread_range_rad
    assert kind_configs("cone", "large", {"spread_range_rad": (0.0, 1.0)})[0].spread_range_rad == (0.0, 1.0)

    run = _run_config(_parser().parse_args(["--objects", "cone,sphere", "--sizes", "large", "--attempts", "1"]))
    config = run.as_json()
    assert config["kind_settings"] == {"cone_large": {"spread_range_rad": [0.0, 0.5]}}
    assert stream_configs(config, "cone", "large")[0].spread_range_rad == (0.0, 0.5)
    assert stream_configs(config, "sphere", "large")[0].spread_range_rad == GraspConfig().spread_range_rad
    overridden = _run_config(_parser().parse_args(["--objects", "cone", "--sizes", "large", "--attempts", "1",
                                                "--set", "spread_range_rad=0,1"])).as_json()
    assert stream_configs(overridden, "cone", "large")[0].spread_range_rad == (0.0, 1.0)

    old = json.loads(json.dumps(config))  # a data set of before the tables: no kind settings, its own bin
    del old["kind_settings"]
    old["scenes"]["cone_large"]["bin"]["inner_m"] = 0.30
    del old["scenes"]["cone_large"]["bin"]["friction"]  # recorded before the bin had one: MuJoCo's default
    grasp, scene = stream_configs(old, "cone", "large")
    assert grasp.spread_range_rad == GraspConfig().spread_range_rad and scene.bin_config.inner_m == 0.30
    assert scene.bin_config.friction == 1.0


def test_every_setting_has_its_reference_row_and_the_page_is_the_table():
    from pathlib import Path

    from mogx.rollout.setting_docs import SETTING_DOCS, reference_table

    assert sorted(SETTING_DOCS) == sorted(setting_names()), "a setting without its row in mogx/rollout/setting_docs.py"
    assert all(meaning and source for _, meaning, source in SETTING_DOCS.values())
    page = (Path(__file__).resolve().parents[1] / "docs" / "settings.md").read_text()
    assert reference_table() in page, "docs/settings.md is not `python -m mogx.rollout.setting_docs`'s table"


def test_a_heaping_bowl_piles_fifty_large_objects_deeper_under_the_hand_than_their_bin():
    """The heaps' reason (mogx.models.scene.HEAP_BOWL): 50 large objects, settled, lie higher and more of
    them within 6 cm of the bin's centre (under the hand) than in their own 0.32 m bin."""
    from mogx.models.scene import BINS, compile_scene, object_qpos_slice, settled_piles

    def pile(config):
        model = compile_scene(config)
        xyz = settled_piles(model, config, [0, 1])[:, object_qpos_slice(model)].reshape(2, -1, 7)[..., :3]
        return xyz[..., 2].max(1).mean(), (np.hypot(xyz[..., 0], xyz[..., 1]) < 0.06).sum(1).mean()

    for kind in ("cuboid", "sphere"):
        top_bin, near_bin = pile(SceneConfig(kind, "large"))
        top_heap, near_heap = pile(SceneConfig(kind, "large", bin=BINS["heap"]))
        assert top_heap > top_bin + 0.01 and near_heap > 1.3 * near_bin, kind
