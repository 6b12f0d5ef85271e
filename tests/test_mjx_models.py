"""Every scene runs in MJX, and MJX agrees with MuJoCo C on a small scene."""

import jax
import jax.numpy as jp
import mujoco
import numpy as np
import pytest
from mujoco import mjx

from mogx.models.objects import OBJECT_KINDS, sizes_of
from mogx.models.scene import BinConfig, SceneConfig, compile_scene, settled_piles
from mogx.rollout.engine import backend_scene


@pytest.mark.parametrize("kind,size", [(k, s) for k in OBJECT_KINDS for s in sizes_of(k)])
def test_every_scene_goes_through_put_model(kind, size):
    # put_model checks that every colliding geom pair has an MJX collision function
    mjx.put_model(compile_scene(SceneConfig(kind=kind, size=size, n_objects=40)))


@pytest.mark.parametrize("kind", ["sphere", "cone", "torus"])  # primitives, convex meshes, capsule ring
def test_mjx_steps_agree_with_mujoco_c(kind):
    # a flat-floored bin: objects resting on the floor plane, away from the creases where
    # the sloped floor's plates meet (there float32 MJX and float64 C part within steps)
    # on the defaults as MJX runs them (awake: MJX has no sleeping islands)
    config = backend_scene(SceneConfig(kind=kind, size="large", n_objects=3, bin=BinConfig(slope_deg=0.0)), "mjx")
    model = compile_scene(config)
    qpos = settled_piles(model, config, [0])[0]
    data = mujoco.MjData(model)
    data.qpos[:], data.ctrl[:] = qpos, model.key_ctrl[0]
    # a cached pile stores positions only: 0.2 s in C lets its objects come to rest on their
    # contacts again (a torus leaning on one capsule of its ring would otherwise still be tipping)
    mujoco.mj_step(model, data, nstep=100)
    # close the fingers so that the hand's drive is part of the comparison
    for k in (1, 2, 3):
        data.actuator(f"bh_f{k}").ctrl = 1.0
    mx = mjx.put_model(model)
    dx = mjx.make_data(model).replace(qpos=jp.asarray(data.qpos), qvel=jp.asarray(data.qvel), ctrl=jp.asarray(data.ctrl))
    step = jax.jit(mjx.step)
    for _ in range(8):
        dx = step(mx, dx)
        mujoco.mj_step(model, data)
    mjx_qpos = np.asarray(dx.qpos)
    assert np.isfinite(mjx_qpos).all() and np.isfinite(np.asarray(dx.qvel)).all()
    # float32 MJX against float64 C: positions within 2 mm, quaternion components within 2e-3
    np.testing.assert_allclose(mjx_qpos, data.qpos, atol=2e-3)


def test_mjx_agrees_with_mujoco_c_on_the_finger_drive():
    """The hand alone, F3 blocked by a post (tests/test_models.py): 1 s of closing at the full drive.
    The free fingers follow C's to float32 precision; the blocked finger, pressing the post through
    the TorqueSwitch's slip clutch at 2.2 N m, parts from C's by up to 0.03 rad (measured)."""
    from test_models import _blocked_hand

    model = _blocked_hand()
    data = mujoco.MjData(model)
    for k in (1, 2, 3):
        data.actuator(f"bh_f{k}").ctrl = 2.4
    mx = mjx.put_model(model)
    dx = mjx.make_data(model).replace(qpos=jp.asarray(data.qpos), ctrl=jp.asarray(data.ctrl))
    tenth = jax.jit(lambda d: jax.lax.fori_loop(0, 50, lambda _, d: mjx.step(mx, d), d))
    adr = lambda name: model.joint(name).qposadr[0]
    free, blocked = [adr(n) for n in ("bh_j12", "bh_j13", "bh_j22", "bh_j23")], [adr(n) for n in ("bh_j32", "bh_j33")]
    for _ in range(10):
        dx = tenth(dx)
        mujoco.mj_step(model, data, nstep=50)
        mjx_qpos = np.asarray(dx.qpos)
        np.testing.assert_allclose(mjx_qpos[free], data.qpos[free], atol=0.005)
        np.testing.assert_allclose(mjx_qpos[blocked], data.qpos[blocked], atol=0.05)
    assert data.qpos[blocked[0]] < 1.0  # the post held the proximal link in both
