"""mogx: multi-object grasping at scale with a simulated BarrettHand."""

import os

__version__ = "0.1.0"

# Offscreen rendering needs its GL platform chosen before mujoco is imported;
# machines without a display (most that run mogx) render through OSMesa.
if "DISPLAY" not in os.environ:
    os.environ.setdefault("MUJOCO_GL", "osmesa")
