"""The paper's objects: 11 basic shapes in two sizes and 8 everyday objects.

Every object is one free body whose collision geometry MJX can handle: spheres,
capsules and boxes, or convex meshes of at most 32 hull vertices (so mesh-mesh
pairs stay cheap in MJX), and the torus as a ring of capsules on one body.

Sizes. The Barrett finger is 25 mm wide and its palm about 90 mm across, so
that a hand holds several objects at once the characteristic size (sphere
diameter, cube side, ...) is 20 mm for `small` and 32 mm for `large`: two to
five large objects fit between the closed fingers and the palm, and more small
ones. Basic shapes are a hard plastic (density 900 kg/m^3, friction 0.7);
everyday objects use their real dimensions, masses and frictions, their single
size is called `real`.
"""

import dataclasses

import mujoco
import numpy as np

BASIC_SHAPES = ("sphere", "hemisphere", "cuboid", "cone", "square_pyramid", "triangular_pyramid",
                "cylinder", "hexagonal_prism", "triangular_prism", "rectangular_prism", "torus")
EVERYDAY_OBJECTS = ("ping_pong_ball", "foam_cube", "ice_cube", "coin", "candy_bar", "strawberry",
                    "bolt", "peanut")
OBJECT_KINDS = BASIC_SHAPES + EVERYDAY_OBJECTS
BASIC_SIZES_M = {"small": 0.025, "large": 0.032}  # docs/models.md says why
EVERYDAY_SIZE = "real"
PLASTIC_DENSITY = 900.0
PLASTIC_FRICTION = 0.7
ROLLING_KINDS = ("sphere", "cone", "cylinder", "torus", "ping_pong_ball")
# Rolling resistance: torque = coefficient (m) * normal force; c_rr ~ 0.03 of a 16 mm radius
# (plastic on a cardboard-like bin floor).
ROLLING_FRICTION_M = 5e-4
TORSIONAL_FRICTION_M = 2e-3


@dataclasses.dataclass(frozen=True)
class Part:
    """One collision geom of an object, in the object's body frame."""
    type: int  # mjtGeom
    size: tuple = (0.0, 0.0, 0.0)
    pos: tuple = (0.0, 0.0, 0.0)
    quat: tuple = (1.0, 0.0, 0.0, 0.0)
    vertices: np.ndarray | None = None  # (n, 3) for meshes; the hull is used


@dataclasses.dataclass(frozen=True)
class ObjectModel:
    """Geometry and material of one object kind at one size."""
    kind: str
    size: str
    parts: tuple[Part, ...]
    mass_kg: float
    friction: float
    radius_m: float  # bounding radius, for spacing the drop
    solref: tuple = (0.004, 1.0)  # contact stiffness; soft for foam
    rgba: tuple = (0.2, 0.5, 0.8, 1.0)
    condim_override: int | None = None  # None: the kind's own (condim)

    @property
    def kind_condim(self) -> int:
        """The kind's own contact dimensionality: round objects get rolling friction (6), the others
        torsional friction (4)."""
        return 6 if self.kind in ROLLING_KINDS else 4

    @property
    def condim(self) -> int:
        """Contact dimensionality of the object's geoms: condim_override, else the kind's own."""
        return self.kind_condim if self.condim_override is None else int(self.condim_override)


def sizes_of(kind: str) -> tuple[str, ...]:
    """The sizes an object kind comes in."""
    check_kind(kind)
    return tuple(BASIC_SIZES_M) if kind in BASIC_SHAPES else (EVERYDAY_SIZE,)


def check_kind(kind: str) -> None:
    if kind not in OBJECT_KINDS:
        raise ValueError(f"unknown object kind {kind!r}; valid kinds: {', '.join(OBJECT_KINDS)}")


def check_size(kind: str, size: str) -> None:
    if size not in sizes_of(kind):
        raise ValueError(f"unknown size {size!r} for {kind!r}; valid sizes: {', '.join(sizes_of(kind))}")


# --- convex point sets (the compiler takes their hull) --------------------------------

def _ring(radius: float, z: float, n: int, phase: float = 0.0) -> np.ndarray:
    a = phase + 2 * np.pi * np.arange(n) / n
    return np.stack([radius * np.cos(a), radius * np.sin(a), np.full(n, z)], axis=1)


def prism_vertices(radius: float, height: float, n_sides: int, phase: float = 0.0) -> np.ndarray:
    """A right prism over a regular n-gon of circumradius `radius`, centred."""
    return np.concatenate([_ring(radius, -height / 2, n_sides, phase), _ring(radius, height / 2, n_sides, phase)])


def pyramid_vertices(radius: float, height: float, n_sides: int, phase: float = 0.0) -> np.ndarray:
    """An n-gon base of circumradius `radius` and an apex; centroid at the origin."""
    base = _ring(radius, -height / 4, n_sides, phase)  # a cone's centroid is at h/4
    return np.concatenate([base, [[0.0, 0.0, 3 * height / 4]]])


def hemisphere_vertices(radius: float) -> np.ndarray:
    """A dome of 3 rings + pole over a 10-gon base (31 points); centroid at the origin."""
    rings = [_ring(radius * np.cos(t), radius * np.sin(t), 10, 0.3 * i) for i, t in enumerate(np.deg2rad([0, 30, 60]))]
    pts = np.concatenate(rings + [[[0.0, 0.0, radius]]])
    pts[:, 2] -= 3 * radius / 8
    return pts


def strawberry_vertices(length: float, radius: float) -> np.ndarray:
    """A berry of revolution, widest near the top, tip down; 25 points."""
    rings = [_ring(f * radius, z * length, 8, 0.4 * i)
             for i, (f, z) in enumerate([(0.75, 0.45), (1.0, 0.2), (0.7, -0.15)])]
    return np.concatenate(rings + [[[0.0, 0.0, -0.5 * length]]])


def peanut_vertices(length: float, radius: float, ridges: int = 6) -> np.ndarray:
    """A peanut in its shell, along z: `ridges` long flat faces tapering to blunt ends (4 rings,
    24 points). A real pod's netted, waisted, often bent shell does not roll as a smooth capsule
    does: the capsule rolls down any slope its rolling friction cannot hold, and under the default
    object_condim=3 (no rolling friction in the pile) the capsule this replaced (2026-12-16, 04880dc) left
    piles on the bin floor's 18 deg still moving after 2 s at the 4 ms step. A body of n faces
    rests on a face while tan(slope) <= tan(pi / n): 30 deg for 6 (tests/test_models.py)."""
    straight, end = length / 2 - radius, length / 2 - 0.3 * radius
    rings = [_ring(f * radius, z, ridges) for f, z in [(0.55, -end), (1.0, -straight), (1.0, straight), (0.55, end)]]
    return np.concatenate(rings)


def _mesh(vertices: np.ndarray) -> Part:
    return Part(type=mujoco.mjtGeom.mjGEOM_MESH, vertices=np.asarray(vertices, float))


def _basic(kind: str, s: float) -> tuple[tuple[Part, ...], float]:
    """Parts and volume (m^3) of a basic shape of characteristic size s (m)."""
    r = s / 2
    g = mujoco.mjtGeom
    if kind == "sphere":
        return (Part(g.mjGEOM_SPHERE, (r, 0, 0)),), 4 / 3 * np.pi * r**3
    if kind == "hemisphere":
        rh = 1.25 * r  # same volume class as the sphere
        return (_mesh(hemisphere_vertices(rh)),), 2 / 3 * np.pi * rh**3
    if kind == "cuboid":
        return (Part(g.mjGEOM_BOX, (r, r, r)),), s**3
    if kind == "cone":
        return (_mesh(pyramid_vertices(r, s, 12)),), np.pi * r * r * s / 3
    if kind == "square_pyramid":
        return (_mesh(pyramid_vertices(r * np.sqrt(2), s, 4, np.pi / 4)),), s * s * s / 3
    if kind == "triangular_pyramid":
        rb = 1.2 * s / np.sqrt(3)  # base side 1.2 s
        return (_mesh(pyramid_vertices(rb, s, 3)),), np.sqrt(3) / 4 * (1.2 * s) ** 2 * s / 3
    if kind == "cylinder":
        return (_mesh(prism_vertices(r, s, 12)),), np.pi * r * r * s
    if kind == "hexagonal_prism":
        return (_mesh(prism_vertices(r, s, 6)),), 3 * np.sqrt(3) / 2 * r * r * s
    if kind == "triangular_prism":
        return (_mesh(prism_vertices(s / np.sqrt(3), 1.2 * s, 3)),), np.sqrt(3) / 4 * s * s * 1.2 * s
    if kind == "rectangular_prism":  # elongated: s/2 x s/2 x 2s
        return (Part(g.mjGEOM_BOX, (s / 4, s / 4, s)),), s * s * s / 2
    if kind == "torus":  # major radius s/2, tube radius s/6, ring of 8 capsules
        return _torus_parts(r, s / 6, 8), 2 * np.pi**2 * r * (s / 6) ** 2
    raise AssertionError(kind)


def _torus_parts(major: float, minor: float, n: int) -> tuple[Part, ...]:
    half_chord = major * np.sin(np.pi / n)
    parts = []
    for i in range(n):
        a = 2 * np.pi * (i + 0.5) / n
        # capsule axis (local z) along the ring tangent
        tangent_angle = a + np.pi / 2
        quat = np.zeros(4)
        qz = np.array([np.cos(tangent_angle / 2), 0, 0, np.sin(tangent_angle / 2)])
        qy = np.array([np.cos(np.pi / 4), 0, np.sin(np.pi / 4), 0])  # capsule z -> x
        mujoco.mju_mulQuat(quat, qz, qy)
        pos = major * np.cos(np.pi / n) * np.array([np.cos(a), np.sin(a), 0])
        parts.append(Part(mujoco.mjtGeom.mjGEOM_CAPSULE, (minor, half_chord, 0), tuple(pos), tuple(quat)))
    return tuple(parts)


def _everyday(kind: str) -> ObjectModel:
    g = mujoco.mjtGeom
    box = lambda x, y, z: (Part(g.mjGEOM_BOX, (x / 2, y / 2, z / 2)),)
    # name: parts, mass kg, friction, bounding radius, solref, colour. Sources in docs/objects.md.
    table: dict[str, tuple[tuple[Part, ...], float, float, float, tuple, tuple]] = {
        # ITTF: 40 mm, 2.7 g; celluloid/plastic on rubber-ish pads
        "ping_pong_ball": ((Part(g.mjGEOM_SPHERE, (0.020, 0, 0)),), 0.0027, 0.5, 0.020, (0.004, 1.0), (1, 0.6, 0.1, 1)),
        # 25 mm polyurethane foam cube, about 30 kg/m^3: light, soft, grippy
        "foam_cube": (box(0.025, 0.025, 0.025), 0.0005, 1.0, 0.022, (0.02, 1.0), (0.9, 0.9, 0.3, 1)),
        # 25 mm ice cube, 917 kg/m^3, wet ice friction about 0.05
        "ice_cube": (box(0.025, 0.025, 0.025), 0.0143, 0.05, 0.022, (0.004, 1.0), (0.7, 0.9, 1.0, 0.7)),
        # US quarter: 24.26 mm x 1.75 mm, 5.67 g (US Mint)
        "coin": ((_mesh(prism_vertices(0.01213, 0.00175, 14)),), 0.00567, 0.4, 0.0125, (0.004, 1.0), (0.8, 0.8, 0.75, 1)),
        # fun-size chocolate bar, about 50 x 22 x 12 mm, 15 g, wrapped
        "candy_bar": (box(0.050, 0.022, 0.012), 0.015, 0.6, 0.028, (0.004, 1.0), (0.5, 0.25, 0.1, 1)),
        # medium strawberry: 30 mm long, 25 mm wide, 12 g, soft and grippy
        "strawberry": ((_mesh(strawberry_vertices(0.030, 0.0125)),), 0.012, 0.9, 0.018, (0.01, 1.0), (0.85, 0.1, 0.1, 1)),
        # M8 x 40 hex bolt, steel, about 21 g: shank capsule + hex head (13 mm AF, 5.3 mm)
        "bolt": ((Part(g.mjGEOM_CAPSULE, (0.004, 0.018, 0), (0, 0, -0.004)),
                  Part(g.mjGEOM_MESH, pos=(0, 0, 0.0165), vertices=prism_vertices(0.0075, 0.0053, 6))),
                 0.021, 0.4, 0.025, (0.004, 1.0), (0.6, 0.6, 0.65, 1)),
        # peanut in its shell: about 30 x 13 mm, 1.5 g
        "peanut": ((_mesh(peanut_vertices(0.030, 0.0065)),),
                   0.0015, 0.7, 0.016, (0.004, 1.0), (0.8, 0.65, 0.4, 1)),
    }
    parts, mass, friction, radius, solref, rgba = table[kind]
    return ObjectModel(kind, EVERYDAY_SIZE, parts, mass, friction, radius, solref, rgba)


def object_model(kind: str, size: str, size_m: float | None = None) -> ObjectModel:
    """The geometry and material of `kind` at `size`; ValueError on unknown names.
    size_m, for a basic shape, replaces the size's characteristic length (BASIC_SIZES_M)."""
    check_size(kind, size)
    if kind in EVERYDAY_OBJECTS:
        if size_m is not None:
            raise ValueError(f"size_m applies to the basic shapes only; {kind!r} comes in its real size")
        return _everyday(kind)
    s = BASIC_SIZES_M[size] if size_m is None else size_m
    if not (np.isfinite(s) and 0.005 <= s <= 0.08):
        raise ValueError(f"size_m must be in [0.005, 0.08] m, got {size_m!r}")
    parts, volume = _basic(kind, s)
    radius = {"rectangular_prism": 1.05 * s, "triangular_prism": 0.75 * s, "torus": 0.7 * s}.get(kind, 0.75 * s)
    return ObjectModel(kind, size, parts, PLASTIC_DENSITY * volume, PLASTIC_FRICTION, radius)


def object_body_name(index: int) -> str:
    """The body of a bin's object `index`; its free joint is object_joint_name, its geoms BODY_gP."""
    return f"obj_{index:03d}"


def object_joint_name(index: int) -> str:
    return f"{object_body_name(index)}_free"


def add_object(spec: mujoco.MjSpec, model: ObjectModel, index: int, pos, quat, collision: dict) -> None:
    """Adds object `index` as a free body named `obj_{index:03d}`."""
    body = spec.worldbody.add_body(name=object_body_name(index), pos=pos, quat=quat)
    body.add_freejoint(name=object_joint_name(index))
    mass_each = model.mass_kg / len(model.parts)
    for p, part in enumerate(model.parts):
        kwargs = dict(type=part.type, pos=part.pos, quat=part.quat, mass=mass_each, rgba=model.rgba,
                      friction=[model.friction, TORSIONAL_FRICTION_M, ROLLING_FRICTION_M], solref=model.solref,
                      condim=model.condim, **collision)
        if part.type == mujoco.mjtGeom.mjGEOM_MESH:
            mesh_name = f"{model.kind}_{model.size}_mesh{p}"
            if spec.mesh(mesh_name) is None:
                spec.add_mesh(name=mesh_name, uservert=part.vertices.ravel().tolist())
            kwargs["meshname"] = mesh_name
        else:
            kwargs["size"] = part.size
        body.add_geom(name=f"{object_body_name(index)}_g{p}", **kwargs)
