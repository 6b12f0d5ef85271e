"""Rendered examples: grasps of a data set replayed on native and drawn offscreen (OSMesa without a GPU)."""

import dataclasses

import numpy as np

from mogx.models import barrett_constants as bh
from mogx.models.render import look_at, render_rgb
from mogx.collect.run import stream_configs
from mogx.rollout.engine import GraspEngine


@dataclasses.dataclass
class Replayer:
    """One GraspEngine per object kind and size of a data set, built on first use; each
    grasp is replayed once however often it is drawn."""
    config: dict  # the data set's run config (Dataset.config)
    engines: dict = dataclasses.field(default_factory=dict)
    drawn: dict = dataclasses.field(default_factory=dict)  # (grasp_id, width, height) -> (image, same)

    def engine(self, kind: str, size: str) -> GraspEngine:
        if (kind, size) not in self.engines:
            grasp, scene = stream_configs(self.config, kind, size)
            self.engines[kind, size] = GraspEngine(scene, grasp, seed=int(self.config["seed"]), backend="native")
        return self.engines[kind, size]

    def render(self, kind: str, size: str, grasp_id: int, held_mask, width: int = 400, height: int = 300):
        """(image of the hand after the hold, whether the replay held the same objects)."""
        key = (int(grasp_id), width, height)
        if key not in self.drawn:
            self.drawn[key] = self._render(kind, size, grasp_id, held_mask, width, height)
        return self.drawn[key]

    def _render(self, kind, size, grasp_id, held_mask, width, height):
        engine = self.engine(kind, size)
        row, data = engine.replay(int(grasp_id), with_data=True)
        same = bool(np.array_equal(row["held_mask"], held_mask))
        if data is None:  # diverged on replay: nothing to draw
            return np.zeros((height, width, 3), np.uint8), same
        # the fingers hang below the palm after the lift: look at them from the side, slightly below
        fingers = data.xpos[engine.model.body(bh.PALM_BODY).id] - [0.0, 0.0, 0.09]
        camera = look_at(fingers, distance_m=0.32, azimuth_deg=120.0, elevation_deg=8.0)
        return render_rgb(engine.model, data, width, height, camera=camera), same
