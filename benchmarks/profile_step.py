"""Where a physics step's time goes: MuJoCo's own timers per pipeline stage, over whole grasps.

    python benchmarks/profile_step.py [--kind sphere --size large] [--grasps 4] [--set NAME=VALUE ...]
                                      [--name NAME]

Steps grasp ids 0..n-1 one at a time on one MjData, exactly as native runs them
(benchmarks/_common.step_grasp), and sums `mjData.timer` per stage: microseconds a
step and the share of the step, with the mean contacts and constraint rows a step and
the solver's mean iterations. One thread, so it reads as the cost a core pays. Writes
benchmarks/results/NAME.json (default profile_step) with the command line.
"""

import argparse

import mujoco
import numpy as np

from _common import add_scene_args, command_line, positive_int, result_name, save, step_grasp
from mogx.rollout.engine import GraspEngine
from mogx.rollout.settings import kind_configs, parse_settings

# the stages of mj_step, nested as MuJoCo times them (mjtTimer)
STAGES = ("STEP", "FORWARD", "POSITION", "POS_KINEMATICS", "POS_INERTIA", "POS_COLLISION", "COL_BROAD",
          "COL_NARROW", "POS_MAKE", "POS_PROJECT", "VELOCITY", "ACTUATION", "CONSTRAINT", "ADVANCE")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_scene_args(parser)
    parser.add_argument("--grasps", type=positive_int, default=4)
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE")
    parser.add_argument("--name", type=result_name, default="profile_step",
                        help="results file: benchmarks/results/NAME.json")
    args = parser.parse_args()
    try:
        grasp, scene = kind_configs(args.kind, args.size, n_objects=args.n_objects, settings=parse_settings(args.set))
    except ValueError as error:
        parser.error(str(error))
    engine = GraspEngine(scene, grasp, seed=0, backend="native", batch_size=1)
    planned = engine.plan(np.arange(args.grasps))
    totals = dict.fromkeys(STAGES, 0.0)
    steps = contacts = rows = iterations = 0
    for g in range(args.grasps):
        for _, _, data, _, _ in step_grasp(engine, planned, g):
            steps += 1
            contacts += data.ncon
            rows += data.nefc
            iterations += int(data.solver_niter[0])
        for stage in STAGES:  # the timers sum over every step of this MjData
            totals[stage] += data.timer[getattr(mujoco.mjtTimer, f"mjTIMER_{stage}")].duration
    step_us = totals["STEP"] / steps * 1e6
    stages = {stage.lower(): dict(us_per_step=totals[stage] / steps * 1e6, share=totals[stage] / totals["STEP"])
              for stage in STAGES}
    print(f"{args.kind} {args.size}, {scene.n_objects} objects, {args.grasps} grasps, {steps} steps: {step_us:.0f} us a step, "
          f"{contacts / steps:.0f} contacts, {rows / steps:.0f} constraint rows, {iterations / steps:.1f} solver iterations")
    for stage, entry in stages.items():
        print(f"    {stage:16s} {entry['us_per_step']:8.1f} us  {entry['share']:6.1%}")
    save(args.name, dict(command=command_line("benchmarks/profile_step.py"), kind=args.kind,
                         size=args.size, n_objects=scene.n_objects, grasps=args.grasps, steps=steps,
                         us_per_step=step_us, contacts_per_step=contacts / steps, rows_per_step=rows / steps,
                         solver_iterations_per_step=iterations / steps, stages=stages), show=False)


if __name__ == "__main__":
    main()
