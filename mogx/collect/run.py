"""What a run is: its streams (kinds and sizes), goal, seed and settings, and each stream's configs."""

import dataclasses
import hashlib
import json

from mogx.models.objects import OBJECT_KINDS, sizes_of
from mogx.models.scene import BinConfig, SceneConfig
from mogx.rollout.config import GraspConfig
from mogx.rollout.settings import KIND_SETTINGS, apply_settings

STREAMS = [(k, s) for k in OBJECT_KINDS for s in sizes_of(k)]  # a global index for grasp ids
IDS_PER_STREAM = 10_000_000


def stream_base(stream: tuple[str, str]) -> int:
    """The grasp id of a stream's first attempt."""
    return STREAMS.index(stream) * IDS_PER_STREAM


@dataclasses.dataclass(frozen=True)
class RunConfig:
    streams: tuple  # ((kind, size), ...) in collection order
    attempts: int | None
    successes: int | None
    max_attempts: int | None  # with successes: give a kind and size up after this many attempts
    n_objects: int
    seed: int
    grasp: GraspConfig  # with the grasp's settings applied
    settings: dict = dataclasses.field(default_factory=dict)  # --set NAME=VALUE, as parse_settings reads them

    def _settings_json(self) -> dict:
        """What the run was asked for, as plain JSON: enough to build every stream's configs."""
        d = dataclasses.asdict(self)
        d["grasp"] = json.loads(self.grasp.to_json())
        d["settings"] = json.loads(json.dumps(self.settings))  # tuples as lists, as read back
        if not self.settings:
            del d["settings"]
        # today's settings per kind and size (KIND_SETTINGS) of this run's streams, so that its data
        # replays with them whatever the table says later
        kind_settings = {f"{k}_{s}": v for (k, s), v in KIND_SETTINGS.items() if (k, s) in self.streams}
        if kind_settings:
            d["kind_settings"] = json.loads(json.dumps(kind_settings))
        return d

    def as_json(self) -> dict:
        d = self._settings_json()
        # Each stream's scene as it resolves today (its bin, its object's geometry and material),
        # so that a resume after a change of mogx's scene defaults is refused like a changed --set.
        d["scenes"] = {f"{kind}_{size}": resolved_scene(stream_configs(d, kind, size)[1]) for kind, size in self.streams}
        return d

    def digest(self) -> str:
        return hashlib.sha256(json.dumps(self.as_json(), sort_keys=True).encode()).hexdigest()[:16]

    def stream_configs(self, kind: str, size: str) -> tuple[GraspConfig, SceneConfig]:
        # from the settings alone: resolving every stream's scene for each one would be quadratic
        return stream_configs(self._settings_json(), kind, size)


def _rounded(vertices):  # to 1 nm: a mesh's trigonometry may differ in its last bits between machines
    return vertices.round(9).tolist()


def resolved_scene(scene: SceneConfig) -> dict:
    """A scene config with every default it reads filled in, as plain JSON."""
    scene_fields = dataclasses.asdict(dataclasses.replace(scene, bin=scene.bin_config))
    obj = dataclasses.asdict(scene.object())
    parts = json.dumps(obj.pop("parts"), default=lambda x: _rounded(x) if hasattr(x, "round") else int(x))
    obj["parts_sha256"] = hashlib.sha256(parts.encode()).hexdigest()[:16]  # its geoms, meshes included
    return json.loads(json.dumps({**scene_fields, "object": obj}))


def stream_configs(config: dict, kind: str, size: str) -> tuple[GraspConfig, SceneConfig]:
    """The grasp and scene configs of one stream of a run, from the run's config as recorded
    (RunConfig.as_json, run.json, a data set's `config` attribute): the one way every part of
    collection and analysis builds them."""
    grasp = GraspConfig.from_json(json.dumps(config["grasp"]))
    scene = SceneConfig(kind, size, int(config["n_objects"]))
    recorded = config.get("scenes", {}).get(f"{kind}_{size}")
    if recorded:  # a recorded run replays in the bin it ran in, whatever today's default bins say
        scene = dataclasses.replace(scene, bin=BinConfig(**recorded["bin"]))
    # the kind's own settings as the run recorded them, then the run's --set, which wins
    settings = {**config.get("kind_settings", {}).get(f"{kind}_{size}", {}), **config.get("settings", {})}
    return apply_settings(grasp, scene, settings)
