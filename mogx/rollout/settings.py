"""Named settings: any GraspConfig or SceneConfig field changed by `name=value`, without editing code.

    grasp, scene = apply_settings(GraspConfig(), SceneConfig("cuboid", "large"),
                                  parse_settings(["spread_range_rad=0,0.5", "n_objects=40", "bin.inner_m=0.26"]))

Names: the fields of GraspConfig, the fields of SceneConfig but its kind, size, hand
(`--hand` sets it) and timestep (the grasp's timestep_s sets it), and `bin.FIELD` for BinConfig. A value is
read by the type of the field: numbers, `a,b` for an interval, `true` or `false`,
`none` for an optional field left at the kind's own. The configs check the
ranges, so a bad value raises ValueError naming the field.
"""

import dataclasses
import typing

from mogx.models import kinds
from mogx.models.scene import BinConfig, SceneConfig
from mogx.rollout.config import GraspConfig

SCENE_FIXED = ("kind", "size", "timestep_s", "bin", "hand")  # set by the stream, the grasp config, bin.FIELD, --hand


def _fields(cls) -> dict:
    return {f.name: f for f in dataclasses.fields(cls)}


def setting_names() -> list[str]:
    """Every name a setting can take."""
    scene = [n for n in _fields(SceneConfig) if n not in SCENE_FIXED]
    return list(_fields(GraspConfig)) + scene + [f"bin.{n}" for n in _fields(BinConfig)]


def _where(name: str):
    """(config class, field name) of a setting name, or ValueError listing the valid names."""
    if name.startswith("bin.") and name[4:] in _fields(BinConfig):
        return BinConfig, name[4:]
    if name in _fields(GraspConfig):
        return GraspConfig, name
    if name in _fields(SceneConfig) and name not in SCENE_FIXED:
        return SceneConfig, name
    raise ValueError(f"unknown setting {name!r}; valid settings: {', '.join(setting_names())}")


def _value_type(field: dataclasses.Field) -> tuple[type, bool]:
    """(the type a field's value is read as, whether it may be None) from its annotation."""
    members = typing.get_args(field.type) or (field.type,)
    optional = type(None) in members
    kinds = [m for m in members if m is not type(None)]
    return kinds[0], optional


def _parse_value(name: str, field: dataclasses.Field, text: str):
    """`text` read as a value of the field's type."""
    kind, optional = _value_type(field)
    word = text.strip().lower()
    try:
        if optional and word == "none":  # an optional field left at the kind's own value
            return None
        if kind is bool:
            if word not in ("true", "false"):
                raise ValueError
            return word == "true"
        if kind is tuple:
            element = int if all(isinstance(v, int) for v in field.default) else float
            values = tuple(element(v) for v in text.split(","))
            if len(values) != len(field.default):
                raise ValueError
            return values
        if kind in (int, float):
            return kind(text)
        return text
    except ValueError:
        raise ValueError(f"setting {name}={text!r}: expected {_expected(field)}") from None


def _expected(field: dataclasses.Field) -> str:
    kind, optional = _value_type(field)
    if kind is bool:
        return "true or false"
    if kind is tuple:
        return f"{len(field.default)} comma-separated numbers"
    return ("an integer" if kind is int else "a number") + (" or none" if optional else "")


def parse_settings(assignments) -> dict:
    """{name: value} from `name=value` strings, each name valid and each value of its field's type;
    a name given twice must have one value."""
    settings = {}
    for text in assignments:
        name, eq, value = text.partition("=")
        name = name.strip()
        if not eq:
            raise ValueError(f"setting {text!r} must be NAME=VALUE; valid names: {', '.join(setting_names())}")
        cls, field = _where(name)
        parsed = _parse_value(name, _fields(cls)[field], value)
        if name in settings and settings[name] != parsed:  # neither silently wins
            raise ValueError(f"setting {name} given twice, as {settings[name]!r} and {parsed!r}; give it once")
        settings[name] = parsed
    return settings


def kind_configs(kind: str, size: str, settings: dict | None = None, n_objects: int | None = None,
                 hand: str = "barrett", kind_own: bool = True) -> tuple[GraspConfig, SceneConfig]:
    """The configs of one kind and size with a hand on mogx's defaults: its own row of mogx.models.kinds
    (its bin, which SceneConfig reads, and its settings) and the hand's settings, then `settings`. With
    kind_own=False the kind's own settings are left out (its bin stays), as a kind's own are measured."""
    scene = SceneConfig(kind, size, hand=hand) if n_objects is None else SceneConfig(kind, size, n_objects, hand=hand)
    return apply_settings(GraspConfig(), scene, {**kinds.kind_settings(kind, size, hand, kind_own), **(settings or {})})


def apply_settings(grasp: GraspConfig, scene: SceneConfig, settings: dict) -> tuple[GraspConfig, SceneConfig]:
    """The configs with `settings` (parse_settings' output, or the same read back from JSON) applied."""
    changes = {GraspConfig: {}, SceneConfig: {}, BinConfig: {}}
    for name, value in settings.items():
        cls, field = _where(name)
        changes[cls][field] = tuple(value) if isinstance(value, list) else value
    grasp = dataclasses.replace(grasp, **changes[GraspConfig])
    if changes[BinConfig]:  # on top of the scene's bin, the size's own unless one was given
        changes[SceneConfig]["bin"] = dataclasses.replace(scene.bin_config, **changes[BinConfig])
    scene = dataclasses.replace(scene, **changes[SceneConfig], timestep_s=grasp.timestep_s)
    return grasp, scene
