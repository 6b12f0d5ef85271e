"""Models: the BarrettHand BH8-282, the paper's objects and bin scenes."""

from mogx.models.objects import BASIC_SHAPES, EVERYDAY_OBJECTS, OBJECT_KINDS, object_model, sizes_of
from mogx.models.scene import BinConfig, SceneConfig, build_spec, compile_scene, settled_piles

__all__ = ["BASIC_SHAPES", "EVERYDAY_OBJECTS", "OBJECT_KINDS", "BinConfig", "SceneConfig", "build_spec",
           "compile_scene", "object_model", "settled_piles", "sizes_of"]
