"""Offscreen pictures of scenes (OSMesa on machines without a GPU, see mogx/__init__)."""

import mujoco
import numpy as np


def render_rgb(model: mujoco.MjModel, data: mujoco.MjData, width: int = 640, height: int = 480,
               camera: str = "side") -> np.ndarray:
    """An (height, width, 3) uint8 image of `data` from the named camera."""
    with mujoco.Renderer(model, height=height, width=width) as renderer:
        renderer.update_scene(data, camera=camera)
        return renderer.render()


def save_png(image: np.ndarray, path) -> None:
    import matplotlib.image

    matplotlib.image.imsave(path, image)
