"""MJX against MuJoCo C on this CPU, in physics steps/s on the same states, side by side in one run.

    python benchmarks/mjx_cpu_steps.py [--n-objects 40] [--batch 8] [--steps 20] [--caps none,128,64] [--warp]

The states: grasps' starting states (the settled pile, the hand above it, its
controls), B of them. MJX: jit(vmap(scan of --steps mjx.step)), timed after its
compile; C: mujoco.rollout on all threads, same states and controls, same steps, on the
same awake model (MJX has no sleeping islands; native, which sleeps, is not timed here).
A grasp costs the same number of steps on both (mjx runs every grasp of a batch
to the longest one's end, so its grasp throughput is this ratio or a little
less). --caps also times MJX with its contact slots capped (the custom numerics
max_geom_pairs = max_contact_points = N: MJX then keeps the N closest pairs of each
collision function and the N deepest contacts of each condim), the lever that
sizes MJX's constraint problem; MuJoCo C has ~90 contacts in these states. --warp
also times MJX-Warp (MuJoCo Warp kernels, dynamic contacts, sized as the mjx-warp
backend sizes them) and its largest qpos difference from C after the steps. Writes
benchmarks/results/mjx_cpu_steps.json.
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

from _common import add_scene_args, positive_int, save
from mogx.models.scene import SceneConfig, compile_scene, home_spec
from mogx.rollout.config import GraspConfig
from mogx.rollout.engine import GraspEngine, backend_scene, resolve_backend
from mogx.rollout import mjx_backend
from mogx.rollout.jax_cache import use_compilation_cache


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_scene_args(parser)
    parser.add_argument("--batch", type=positive_int, default=8)
    parser.add_argument("--steps", type=positive_int, default=20)
    parser.add_argument("--caps", type=_caps, default="none",
                        help="comma-separated contact caps to time: whole numbers >= 1, or 'none' for uncapped")
    parser.add_argument("--warp", action="store_true", help="also time MJX-Warp (needs the extra: mogx[warp])")
    args = parser.parse_args()
    if args.warp:
        try:
            resolve_backend("mjx-warp")
        except ValueError as error:
            parser.error(str(error))
    use_compilation_cache()
    engine = GraspEngine(SceneConfig(args.kind, args.size, args.n_objects), GraspConfig(), seed=0, backend="native")
    # C and MJX on the scene as MJX runs it: awake (native's sleeping islands would freeze in C
    # what MJX moves, and its difference from C would measure that, not MJX)
    awake = backend_scene(engine.scene, "mjx")
    model = compile_scene(awake)
    planned = engine.plan(np.arange(args.batch))
    qpos, ctrl = planned.qpos0, planned.ctrl0

    mjx_runs = {cap: _time_mjx(_capped(awake, cap) if cap != "none" else model, qpos, ctrl, args.steps)
                for cap in args.caps}
    if args.warp:
        mjx_runs["warp"] = _time_mjx(model, qpos, ctrl, args.steps, warp_sizes=mjx_backend.warp_sizes(engine.model, engine.piles))

    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    data = mujoco.MjData(model)
    state = np.zeros((args.batch, mujoco.mj_stateSize(model, spec)))
    for g in range(args.batch):
        data.qpos[:], data.ctrl[:], data.qvel[:] = qpos[g], ctrl[g], 0.0
        mujoco.mj_getState(model, data, state[g], spec)
    controls = np.repeat(ctrl[:, None, :], args.steps, axis=1)
    datas = [mujoco.MjData(model) for _ in range(os.cpu_count())]
    start = time.perf_counter()
    final, _ = mujoco.rollout.rollout(model, datas, state, controls, nstep=args.steps)
    c_s = time.perf_counter() - start
    c_qpos = final[:, -1, 1:1 + model.nq]  # the state's first entry is the time

    steps = args.batch * args.steps
    result = dict(machine=f"{os.cpu_count()} CPU threads", scene=f"{args.kind} {args.size} x{args.n_objects}",
                  batch=args.batch, steps=args.steps, c_steps_per_s=steps / c_s)
    for cap, (compile_and_first, mjx_s, mjx_qpos) in mjx_runs.items():
        suffix = {"none": "", "warp": "_warp"}.get(cap, f"_cap{cap}")
        result[f"mjx{suffix}_compile_and_first_call_s"] = compile_and_first
        result[f"mjx{suffix}_steps_per_s"] = steps / mjx_s
        result[f"mjx{suffix}_over_c"] = steps / mjx_s / result["c_steps_per_s"]
        result[f"mjx{suffix}_max_qpos_diff_from_c"] = float(np.abs(mjx_qpos - c_qpos).max())
    save("mjx_cpu_steps", result)


def _caps(text: str) -> list[str]:
    """argparse type of --caps: 'none' or counts >= 1, comma-separated."""
    caps = text.split(",")
    for cap in caps:
        if cap != "none":
            positive_int(cap)  # raises argparse.ArgumentTypeError naming the bad cap
    return caps


def _capped(scene: SceneConfig, cap: str) -> mujoco.MjModel:
    spec = home_spec(scene)
    for name in ("max_geom_pairs", "max_contact_points"):
        spec.add_numeric(name=name, data=[int(cap)])
    return spec.compile()


def _time_mjx(model, qpos, ctrl, n_steps, warp_sizes=None) -> tuple[float, float, np.ndarray]:
    """(compile and first call s, a second call s, final qpos) of jit(vmap(scan of n_steps mjx.step));
    MJX-Warp with warp_sizes = (contacts, constraint rows) per world."""
    if warp_sizes is None:
        mx, d0 = mjx.put_model(model), mjx.make_data(model)
    else:
        contacts, rows = warp_sizes
        mx = mjx.put_model(model, impl="warp")
        d0 = mjx.make_data(model, impl="warp", naconmax=len(qpos) * contacts, njmax=rows)
    run = jax.jit(jax.vmap(lambda q, c: jax.lax.scan(
        lambda d, _: (mjx.step(mx, d), None), d0.replace(qpos=q, ctrl=c), None, length=n_steps)[0].qpos))
    q, c = jp.asarray(qpos, d0.qpos.dtype), jp.asarray(ctrl, d0.ctrl.dtype)
    start = time.perf_counter()
    run(q, c).block_until_ready()
    compile_and_first = time.perf_counter() - start
    start = time.perf_counter()
    final = run(q, c).block_until_ready()
    return compile_and_first, time.perf_counter() - start, np.asarray(final, np.float64)


if __name__ == "__main__":
    main()
