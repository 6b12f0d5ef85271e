"""The hand against its published kinematics, and bin scenes in MuJoCo C."""

import dataclasses
import subprocess
import sys

import mujoco
import numpy as np
import pytest

from mogx.models.hands.barrett import barrett_constants as bh
from mogx.models import wrist
from mogx.models.objects import OBJECT_KINDS, Part, add_object, object_model, sizes_of
from mogx.models.scene import (SMOOTH_PLASTIC_FRICTION, SceneConfig, BinConfig, add_hand, compile_scene, settle,
                               object_qpos_slice)


def hand_spec(hand: str = "barrett") -> mujoco.MjSpec:
    """A spec holding a hand alone (no bin, no objects)."""
    spec = mujoco.MjSpec()
    spec.compiler.degree = False
    spec.option.timestep = 0.002
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    add_hand(spec, SceneConfig(hand=hand))
    return spec


def objects_in_bin(model: mujoco.MjModel, qpos: np.ndarray, bin_config: BinConfig) -> np.ndarray:
    """Per object, whether its centre lies inside the bin: within its walls, above its floor (1 mm
    to spare) and below 10 cm over its rim."""
    pos = qpos[object_qpos_slice(model)].reshape(-1, 7)[:, :3]
    half = bin_config.inner_m / 2
    return ((np.abs(pos[:, 0]) < half) & (np.abs(pos[:, 1]) < half) & (pos[:, 2] > -0.001)
            & (pos[:, 2] < bin_config.wall_height_m + 0.1))


# --- an independent forward kinematics from the Barrett D-H table (Craig's convention)
def _rx(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]])


def _rz(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])


def _t(x=0.0, z=0.0):
    m = np.eye(4)
    m[0, 3], m[2, 3] = x, z
    return m


def _dh_row(a, alpha, d, theta):
    return _rx(alpha) @ _t(x=a) @ _rz(theta) @ _t(z=d)


def dh_points(k, spread, proximal, distal):
    """Palm-frame positions of the proximal axis, distal axis and fingertip of finger k."""
    r, j = (-1, 1, 0)[k - 1], (1, 1, -1)[k - 1]
    t1 = _dh_row(r * 0.025, 0, 0.076, r * spread - j * np.pi / 2)
    t2 = t1 @ _dh_row(0.050, np.pi / 2, 0, proximal)
    t3 = t2 @ _dh_row(0.070, 0, 0, distal + np.deg2rad(42))
    tip = t3 @ _dh_row(0.050, -np.pi / 2, 0.0095, 0)
    return t2[:3, 3], t3[:3, 3], tip[:3, 3]


@pytest.fixture(scope="module")
def hand():
    spec = hand_spec()
    spec.option.gravity = [0, 0, 0]
    model = spec.compile()
    return model, mujoco.MjData(model)


@pytest.mark.parametrize("spread,proximal,distal", [(0, 0, 0), (0.7, 1.0, 0.33), (np.pi, 2.4, 0.8), (1.5, 0.3, 0.6)])
def test_kinematics_match_dh_table(hand, spread, proximal, distal):
    model, data = hand
    data.qpos[:] = 0
    for k in bh.FINGERS:
        if k < 3:
            data.joint(f"bh_j{k}1").qpos = spread
        data.joint(f"bh_j{k}2").qpos = proximal
        data.joint(f"bh_j{k}3").qpos = distal
    mujoco.mj_kinematics(model, data)
    palm = data.body("bh_palm")
    to_palm = lambda p: palm.xmat.reshape(3, 3).T @ (p - palm.xpos)
    for k in bh.FINGERS:
        prox_axis, dist_axis, tip = dh_points(k, spread, proximal, distal)
        got_prox = to_palm(data.xanchor[model.joint(f"bh_j{k}2").id])
        got_dist = to_palm(data.xanchor[model.joint(f"bh_j{k}3").id])
        got_tip = to_palm(data.site(f"bh_f{k}_tip").xpos)
        np.testing.assert_allclose(got_prox, prox_axis, atol=2e-3)
        np.testing.assert_allclose(got_dist, dist_axis, atol=2e-3)
        np.testing.assert_allclose(got_tip, tip, atol=2e-3)
    # and the link lengths themselves
    for k in bh.FINGERS:
        a = to_palm(data.xanchor[model.joint(f"bh_j{k}2").id])
        b = to_palm(data.xanchor[model.joint(f"bh_j{k}3").id])
        assert abs(np.linalg.norm(b - a) - 0.070) < 2e-3


def test_joint_ranges_and_mass(hand):
    model, _ = hand
    for name in bh.SPREAD_JOINTS:
        np.testing.assert_allclose(model.joint(name).range, [0, np.pi])
    for name in bh.PROXIMAL_JOINTS:
        np.testing.assert_allclose(model.joint(name).range, [0, np.deg2rad(140)])
    for name in bh.DISTAL_JOINTS:
        np.testing.assert_allclose(model.joint(name).range, [0, 0.84])
    # four hand motors as on the real hand, plus the wrist's four servos
    actuators = {model.actuator(i).name for i in range(model.nu)}
    assert actuators == {"bh_f1", "bh_f2", "bh_f3", "bh_spread", *wrist.joint_names("bh_")}
    assert 0.9 <= model.body_subtreemass[model.body("bh_palm").id] <= 1.2
    assert model.nsensor == 96 + 3 + 8
    assert sum(model.sensor(i).name.startswith("bh_tactile_") for i in range(model.nsensor)) == 96


def _run_hand(model, data, motor_target, seconds):
    for k in bh.FINGERS:
        data.actuator(f"bh_f{k}").ctrl = motor_target
    for _ in range(int(seconds / model.opt.timestep)):
        mujoco.mj_step(model, data)


def test_free_closing_couples_distal_at_one_third():
    model = hand_spec().compile()
    data = mujoco.MjData(model)
    for target in (0.4, 1.0, 1.8, 2.4):
        _run_hand(model, data, target, 0.8)
        for k in bh.FINGERS:
            proximal, distal = data.joint(f"bh_j{k}2").qpos[0], data.joint(f"bh_j{k}3").qpos[0]
            assert proximal == pytest.approx(target, abs=0.05)
            assert distal / proximal == pytest.approx(1 / 3, rel=0.10)
    assert data.warning.number.sum() == 0


def _blocked_hand():
    """The hand with a fixed post that stops F3's proximal link near 40 deg of flexion; 3 cm deep, so that
    the finger's 2.2 N m stall cannot push the link through it."""
    spec = hand_spec()
    # F3's proximal link swings in the palm's y-z plane from (0, 0.05, 0.076); the palm
    # faces world -z, so a post at 45 deg along the link sits at world y ~ -(0.05 + 0.035),
    # z ~ -(0.076 + 0.035): the palm frame is flipped about x.
    spec.worldbody.add_geom(name="post", type=mujoco.mjtGeom.mjGEOM_BOX, pos=[0, -0.093, -0.128],
                            size=[0.03, 0.005, 0.015], contype=4, conaffinity=2)
    return spec.compile()


def test_torqueswitch_breakaway_keeps_distal_closing():
    model = _blocked_hand()
    data = mujoco.MjData(model)
    _run_hand(model, data, 2.4, 0.5)
    proximal_early, distal_early = data.joint("bh_j32").qpos[0], data.joint("bh_j33").qpos[0]
    _run_hand(model, data, 2.4, 1.0)
    proximal, distal = data.joint("bh_j32").qpos[0], data.joint("bh_j33").qpos[0]
    assert proximal < 1.2, "the post must block F3's proximal link"
    assert proximal < proximal_early + 0.01, "the blocked proximal link does not advance"
    assert distal > distal_early + 0.1, "after breakaway the distal joint keeps closing"
    assert distal > proximal / 3 + 0.3
    # the free fingers closed fully
    assert data.joint("bh_j12").qpos[0] == pytest.approx(2.4, abs=0.05)
    # bounded force: the link stalls on the post instead of passing through it
    post = model.geom("post").id
    depth = [c.dist for c in data.contact[: data.ncon] if post in (c.geom1, c.geom2)]
    assert depth and min(depth) > -0.003
    assert data.warning.number.sum() == 0


@pytest.mark.parametrize("shape,slope_deg", [("ridged", BinConfig().slope_deg), ("ridged", 28.0), ("ridged", 32.0),
                                             ("capsule", BinConfig().slope_deg)])
def test_a_peanut_rests_on_the_bin_slope_where_a_smooth_capsule_rolls(shape, slope_deg):
    """Statics with no rolling friction at all (condim 3, the pile's contacts under object_condim=3):
    a body of n long faces laid on a face rests while tan(slope) <= tan(pi / n) (and <= mu); a
    smooth capsule rolls down any slope."""
    slope = np.deg2rad(slope_deg)
    peanut = dataclasses.replace(object_model("peanut", "real"), condim_override=3)
    vertices = peanut.parts[0].vertices
    ridges = int((vertices[:, 2] == vertices[:, 2].max()).sum())
    radius = np.linalg.norm(vertices[:, :2], axis=1).max()
    lying_m = radius * np.cos(np.pi / ridges)  # its axis above a face
    if shape == "capsule":
        peanut = dataclasses.replace(peanut, parts=(Part(mujoco.mjtGeom.mjGEOM_CAPSULE, (radius, 0.0085, 0)),))
        lying_m = radius
    rests = shape == "ridged" and np.tan(slope) <= min(np.tan(np.pi / ridges), peanut.friction)
    spec = mujoco.MjSpec()
    spec.option.timestep = 0.004
    tilt = np.array([np.cos(slope / 2), np.sin(slope / 2), 0, 0])  # about x: the fall line runs along y
    spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[1, 1, 0.01], quat=tilt)
    level, laid = np.zeros(4), np.zeros(4)  # its long axis (z) along x, then a face (not a ridge) down
    mujoco.mju_mulQuat(level, tilt, [np.cos(np.pi / 4), 0, np.sin(np.pi / 4), 0])
    mujoco.mju_mulQuat(laid, level, [np.cos(np.pi / ridges / 2), 0, 0, np.sin(np.pi / ridges / 2)])
    normal = np.array([0, -np.sin(slope), np.cos(slope)])
    add_object(spec, peanut, 0, pos=normal * lying_m, quat=laid, collision={})
    model = spec.compile()
    data = mujoco.MjData(model)
    for _ in range(250):  # 1 s
        mujoco.mj_step(model, data)
    speed_m_s = np.linalg.norm(data.qvel[:3])
    assert (speed_m_s < 0.01) if rests else (speed_m_s > 0.5), speed_m_s  # soft contacts creep a few mm/s


@pytest.mark.parametrize("slope_deg,bin_friction", [(18.0, SMOOTH_PLASTIC_FRICTION), (25.0, SMOOTH_PLASTIC_FRICTION),
                                                    (25.0, 1.0)])
def test_a_coin_slides_down_the_bin_floor_only_where_coulomb_says(slope_deg, bin_friction):
    """A coin laid flat on the bin's sloped floor slides where tan(slope) exceeds the pair's friction, which
    MuJoCo takes as the larger of the two geoms': the coin's 0.4 against a smooth plastic bin (tan 18 deg = 0.32
    holds it, tan 25 deg = 0.47 does not), and 1.0 against a bin of MuJoCo's default friction, which holds it
    on either slope."""
    config = SceneConfig(kind="coin", size="real", n_objects=1,
                         bin=BinConfig(inner_m=0.20, flat_m=0.06, slope_deg=slope_deg, friction=bin_friction))
    model = compile_scene(config)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    slope, b = np.deg2rad(slope_deg), config.bin_config
    run_m = (b.inner_m - b.flat_m) / 4  # halfway up the +x plate, whose face rises along x
    coin = object_qpos_slice(model)
    data.qpos[coin][:3] = [b.flat_m / 2 + run_m, 0.0, run_m * np.tan(slope) + 0.00175 / 2 / np.cos(slope) + 1e-4]
    data.qpos[coin][3:] = [np.cos(-slope / 2), 0.0, np.sin(-slope / 2), 0.0]  # flat on the face, tilted about y
    start_x = data.qpos[coin][0]
    for _ in range(250):  # 1 s
        mujoco.mj_step(model, data)
    slid_m = start_x - data.qpos[coin][0]
    mu = max(object_model("coin", "real").friction, bin_friction)
    assert (slid_m > 0.02) if np.tan(slope) > mu else (abs(slid_m) < 0.002), slid_m


@pytest.mark.parametrize("kind,size", [(k, s) for k in OBJECT_KINDS for s in sizes_of(k)])
def test_pile_settles_inside_the_bin(kind, size):
    config = SceneConfig(kind=kind, size=size, n_objects=40)
    model = compile_scene(config)
    qpos, settle_time_s = settle(model, config, seed=1)
    assert settle_time_s is not None and settle_time_s <= 2.0  # None: still moving when settling gave up
    assert np.isfinite(qpos).all()
    assert objects_in_bin(model, qpos, config.bin_config).all()
    hull_sizes = [model.mesh_vertnum[i] for i in range(model.nmesh)]
    assert all(n <= 32 for n in hull_sizes)
    assert abs(model.body_mass[model.body("obj_000").id] - object_model(kind, size).mass_kg) < 1e-9


def test_pile_is_deterministic_for_a_seed():
    config = SceneConfig(kind="cone", size="small", n_objects=12)
    model = compile_scene(config)
    a, _ = settle(model, config, seed=3)
    b, _ = settle(model, config, seed=3)
    c, _ = settle(model, config, seed=4)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a[object_qpos_slice(model)], c[object_qpos_slice(model)])


@pytest.mark.parametrize("kwargs,message", [
    (dict(kind="pyramid"), "valid kinds: sphere, hemisphere"),
    (dict(kind="cone", size="huge"), "valid sizes: small, large"),
    (dict(kind="coin", size="small"), "valid sizes: real"),
    (dict(n_objects=0), r"\[1, 200\]"),
    (dict(n_objects=201), r"\[1, 200\]"),
])
def test_bad_scene_config_names_the_value(kwargs, message):
    with pytest.raises(ValueError, match=message):
        SceneConfig(**kwargs)


@pytest.mark.parametrize("field", ["inner_m", "wall_height_m", "wall_thickness_m", "flat_m"])
def test_bad_bin_dimension(field):
    with pytest.raises(ValueError, match=field):
        BinConfig(**{field: -0.1})


@pytest.mark.parametrize("kwargs,field", [(dict(slope_deg=60), "slope_deg"), (dict(flat_m=0.5), "flat_m"),
                                          (dict(wall_height_m=0.03), "wall_height_m"), (dict(friction=-0.1), "friction")])
def test_bad_bin_shape(kwargs, field):
    with pytest.raises(ValueError, match=field):
        BinConfig(**kwargs)


def test_sloped_floor_gathers_the_pile():
    """On the bowl-like floor a pile is deeper than on a flat floor of the same bin."""
    heights = []
    for slope in (0.0, 18.0):
        config = SceneConfig(kind="cuboid", size="large", n_objects=40, bin=BinConfig(slope_deg=slope))
        model = compile_scene(config)
        qpos, _ = settle(model, config, seed=0)
        z = qpos[object_qpos_slice(model)].reshape(-1, 7)[:, 2]
        r = np.linalg.norm(qpos[object_qpos_slice(model)].reshape(-1, 7)[:, :2], axis=1)
        heights.append((z.max(), np.median(r)))
    (flat_top, flat_r), (bowl_top, bowl_r) = heights
    assert bowl_r < flat_r  # objects gather towards the centre
    assert bowl_top > flat_top + 0.01  # into a deeper pile (measured: 72 mm against 54 mm)


def test_cli_render_and_export(tmp_path):
    png, xml = tmp_path / "scene.png", tmp_path / "scene.xml"
    run = lambda *a: subprocess.run([sys.executable, "-m", "mogx.models", *a], capture_output=True, text=True)
    assert run("render", "--object", "cone", "--size", "large", "--n-objects", "10", "--out", str(png),
               "--width", "160", "--height", "120").returncode == 0
    import matplotlib.image

    image = matplotlib.image.imread(png)
    assert image.shape[:2] == (120, 160) and image[..., :3].std() > 0.02
    assert run("export", "--object", "torus", "--size", "small", "--out", str(xml)).returncode == 0
    exported = mujoco.MjModel.from_xml_path(str(xml))
    assert exported.nbody > 10
    home = compile_scene(SceneConfig("torus", "small"))  # the file carries the parked-hand keyframe
    np.testing.assert_allclose(exported.key_qpos, home.key_qpos)
    np.testing.assert_allclose(exported.key_ctrl, home.key_ctrl)
    bad = run("render", "--object", "cones", "--out", str(png))
    assert bad.returncode == 2 and "valid kinds" in bad.stderr
    bad = run("export", "--object", "cone", "--size", "medium", "--out", str(xml))
    assert bad.returncode == 2 and "valid sizes" in bad.stderr


def test_scene_levers_reach_the_compiled_model():
    """size_m, the frictions, the contact softness, the push limit and the finger drive land where MuJoCo
    reads them."""
    config = SceneConfig("cuboid", "large", n_objects=3, size_m=0.04, object_friction=0.35, object_solref_s=0.02,
                         hand_friction=1.5, wrist_push_n=5.0, finger_stall_nm=1.0, breakaway_nm=0.7,
                         hand_solref_s=0.01)
    model = compile_scene(config)
    cube = model.geom("obj_000_g0").id
    np.testing.assert_allclose(model.geom_size[cube], [0.02, 0.02, 0.02])  # a 40 mm cube: half sides 20 mm
    np.testing.assert_allclose(model.body_mass[model.body("obj_000").id], 900.0 * 0.04**3)
    assert model.geom_friction[cube][0] == 0.35 and model.geom_solref[cube][0] == 0.02
    hand = np.flatnonzero(model.geom_contype == 2)
    assert len(hand) and (model.geom_friction[hand, 0] == 1.5).all() and (model.geom_solref[hand, 0] == 0.01).all()
    np.testing.assert_allclose(model.actuator_forcerange[model.actuator("bh_wrist_z").id], [-5.0, 25.0])
    for k in bh.FINGERS:
        np.testing.assert_allclose(model.actuator_forcerange[model.actuator(f"bh_f{k}").id], [-1.0, 1.0])
        assert model.tendon_frictionloss[model.tendon(f"bh_f{k}_torqueswitch").id] == 0.7
    for bad in (dict(size_m=0.2), dict(wrist_push_n=500.0), dict(object_friction=-1.0), dict(finger_stall_nm=0.0),
                dict(hand_solref_s=1.0)):
        with pytest.raises(ValueError, match=next(iter(bad))):
            SceneConfig("cuboid", "large", **bad)
    with pytest.raises(ValueError, match="basic shapes only"):
        SceneConfig("coin", "real", size_m=0.03)
    # a stall below the default breakaway alone would lock the TorqueSwitch
    with pytest.raises(ValueError, match=r"breakaway_nm \(1\.8\d*\) must be at most finger_stall_nm \(0\.6\)"):
        SceneConfig("cuboid", "large", finger_stall_nm=0.6)


def test_small_shapes_get_a_bin_scaled_with_them():
    """50 objects pile about as deep for either size: the small shapes' bin is scaled with them, and an
    explicit bin replaces it."""
    ratio = SceneConfig("cuboid", "small").bin_config.inner_m / SceneConfig("cuboid", "large").bin_config.inner_m
    assert ratio == pytest.approx(0.025 / 0.032, abs=0.05)
    assert SceneConfig("ping_pong_ball", "real").bin_config == BinConfig()  # no bin of its own
    assert SceneConfig("bolt", "real").bin_config == SceneConfig("cuboid", "small").bin_config  # its own (kinds.py)
    assert SceneConfig("cuboid", "small", bin=BinConfig()).bin_config == BinConfig()
    # the size's bin follows the size: a small scene replaced with the large size gets the large bin
    assert dataclasses.replace(SceneConfig("cuboid", "small"), size="large").bin_config == BinConfig()

    def top_m(config):  # the highest object centre of a settled pile
        model = compile_scene(config)
        return settle(model, config, seed=1)[0][object_qpos_slice(model)].reshape(-1, 7)[:, 2].max()

    large_top = top_m(SceneConfig("cuboid", "large"))
    # measured: 0.057 m in the small bin, 0.045 m in the large one, 0.070 m for the large cubes
    assert abs(top_m(SceneConfig("cuboid", "small")) - large_top) < 0.015
    assert abs(top_m(SceneConfig("cuboid", "small", bin=BinConfig())) - large_top) > 0.02


def test_the_large_bin_clears_the_open_claw():
    """The open claw at the preshape, tips down on the floor, at the approach's widest wrist
    offsets, every yaw and spread: no box of the hand below the rim reaches the inner walls."""
    from mogx.rollout.config import GraspConfig
    from mogx.rollout.scene_state import SceneLayout, set_hand_pose

    config = GraspConfig()
    reach = max(abs(v) for v in (*config.x_range_m, *config.y_range_m))
    scene = SceneConfig("cuboid", "large", 1)
    model = compile_scene(scene)
    layout = SceneLayout.of(model, scene, config.preshape_rad)
    data = mujoco.MjData(model)
    signs = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).reshape(3, -1).T
    widest = 0.0
    for spread in np.linspace(0, np.pi, 7):
        for yaw in np.linspace(0, np.pi / 2, 5):
            qpos = model.qpos0.copy()
            set_hand_pose(layout, qpos, reach, reach, layout.tip_below_wrist_m, yaw, spread, config.preshape_rad)
            data.qpos[:] = qpos
            mujoco.mj_kinematics(model, data)
            for g in layout.hand_geoms:
                corners = data.geom_xpos[g] + (signs * model.geom_size[g]) @ data.geom_xmat[g].reshape(3, 3).T
                below_rim = corners[corners[:, 2] < scene.bin_config.wall_height_m]
                if len(below_rim):
                    widest = max(widest, np.abs(below_rim[:, :2]).max())
    # measured: 0.156 m, at a spread of pi/2 (the finger joints 0.126 m out) and the widest offset
    assert 0.12 < widest < scene.bin_config.inner_m / 2
