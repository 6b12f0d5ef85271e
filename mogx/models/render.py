"""Offscreen pictures of scenes (OSMesa on machines without a GPU, see mogx/__init__)."""

import mujoco
import numpy as np


def render_rgb(model: mujoco.MjModel, data: mujoco.MjData, width: int = 640, height: int = 480,
               camera: "str | mujoco.MjvCamera" = "side") -> np.ndarray:
    """An (height, width, 3) uint8 image of `data` from the named camera (or a free MjvCamera)."""
    with mujoco.Renderer(model, height=height, width=width) as renderer:
        renderer.update_scene(data, camera=camera)
        return renderer.render()


def look_at(target_m, distance_m: float = 0.4, azimuth_deg: float = 135.0, elevation_deg: float = -20.0
            ) -> mujoco.MjvCamera:
    """A free camera looking at a point: for close-ups of the hand wherever it is."""
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.lookat[:] = target_m
    camera.distance, camera.azimuth, camera.elevation = distance_m, azimuth_deg, elevation_deg
    return camera


def save_png(image: np.ndarray, path) -> None:
    import matplotlib.image

    matplotlib.image.imsave(path, image)
