"""MJX against MuJoCo C on this CPU, in physics steps/s on the same states, side by side in one run.

    python benchmarks/mjx_cpu_steps.py [--n-objects 40] [--batch 8] [--steps 20]

The states: grasps' starting states (the settled pile, the hand above it, its
controls), B of them. MJX: jit(vmap(scan of --steps mjx.step)), timed after its
compile; C: mujoco.rollout on all threads, same states and controls, same steps.
A grasp costs the same number of steps on both (mjx runs every grasp of a batch
to the longest one's end, so its grasp throughput is this ratio or a little
less). Writes benchmarks/results/mjx_cpu_steps.json.
"""

import argparse
import os
import time

import jax
import jax.numpy as jp
import mujoco
import mujoco.rollout
import numpy as np
from mujoco import mjx

from _common import add_scene_args, save
from mogx.models.scene import SceneConfig
from mogx.rollout.config import GraspConfig
from mogx.rollout.engine import GraspEngine
from mogx.rollout.mjx_backend import use_compilation_cache


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_scene_args(parser)
    parser.add_argument("--batch", type=int, default=8)
    parser.add_argument("--steps", type=int, default=20)
    args = parser.parse_args()
    use_compilation_cache()
    engine = GraspEngine(SceneConfig(args.kind, args.size, args.n_objects), GraspConfig(), seed=0, backend="native")
    model = engine.model
    _, plan, schedule = engine.plan(np.arange(args.batch))
    starts = [engine.initial_state(g, plan, schedule) for g in range(args.batch)]
    qpos, ctrl = np.stack([s[0] for s in starts]), np.stack([s[1] for s in starts])

    mx, d0 = mjx.put_model(model), mjx.make_data(model)
    run = jax.jit(jax.vmap(lambda q, c: jax.lax.scan(
        lambda d, _: (mjx.step(mx, d), None), d0.replace(qpos=q, ctrl=c), None, length=args.steps)[0].qpos))
    q, c = jp.asarray(qpos, d0.qpos.dtype), jp.asarray(ctrl, d0.ctrl.dtype)
    start = time.perf_counter()
    run(q, c).block_until_ready()
    compile_and_first = time.perf_counter() - start
    start = time.perf_counter()
    run(q, c).block_until_ready()
    mjx_s = time.perf_counter() - start

    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    data = mujoco.MjData(model)
    state = np.zeros((args.batch, mujoco.mj_stateSize(model, spec)))
    for g in range(args.batch):
        data.qpos[:], data.ctrl[:], data.qvel[:] = qpos[g], ctrl[g], 0.0
        mujoco.mj_getState(model, data, state[g], spec)
    controls = np.repeat(ctrl[:, None, :], args.steps, axis=1)
    datas = [mujoco.MjData(model) for _ in range(os.cpu_count())]
    start = time.perf_counter()
    mujoco.rollout.rollout(model, datas, state, controls, nstep=args.steps)
    c_s = time.perf_counter() - start

    steps = args.batch * args.steps
    result = dict(machine=f"{os.cpu_count()} CPU threads", scene=f"{args.kind} {args.size} x{args.n_objects}",
                  batch=args.batch, steps=args.steps, mjx_compile_and_first_call_s=compile_and_first,
                  mjx_steps_per_s=steps / mjx_s, c_steps_per_s=steps / c_s)
    result["mjx_over_c"] = result["mjx_steps_per_s"] / result["c_steps_per_s"]
    save("mjx_cpu_steps", result)


if __name__ == "__main__":
    main()
