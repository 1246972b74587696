"""The MuJoCo model of the arm: one MJCF file, many truths.

``models/two_link_elbow.xml`` holds the arm of paper Table 1. ``build_model`` edits it through
``mujoco.MjSpec`` for any true parameters, gravity, time step and payload, so the plant, the
validator and the tests all compile the same file. ``ModelIds`` resolves names to IDs once, and
``apply_payload`` changes a compiled model in place (grasp/release mid-run) the same way the
spec builder does, so both paths give the same plant.
"""

from __future__ import annotations

import copy
import functools
from collections.abc import Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import mujoco
import numpy as np

from afsmc.arm.params import ArmParams, Payload, PlantEffects

__all__ = [
    "MODEL_FILE",
    "ModelIds",
    "apply_payload",
    "batch_model",
    "build_model",
    "build_spec",
    "exact_xml",
    "model_path",
    "models_dir",
    "set_spec_payload",
    "side_by_side",
]

MODEL_FILE = "two_link_elbow.xml"
POINT_INERTIA = 1e-9  # kg m^2: a point mass that MuJoCo still accepts as a body inertia


@functools.cache
def models_dir() -> Path:
    """The shipped MJCF models (``models/`` in the source tree, the package ``afsmc._models``).

    A source checkout's own ``models/`` wins, so that an editable install made from another
    checkout never hides the files of the tree that is imported."""
    source = Path(__file__).resolve().parents[2] / "models"
    if (source / "__init__.py").is_file() and (source / MODEL_FILE).is_file():
        return source
    return Path(str(resources.files("afsmc._models")))


def model_path(name: str = MODEL_FILE) -> Path:
    """Path of a model shipped with the package (``models/`` in the source tree)."""
    return models_dir() / name


def build_spec(
    true_params: ArmParams,
    *,
    payload: Payload | None = None,
    timestep: float | None = None,
    path: Path | str | None = None,
    effects: PlantEffects | None = None,
) -> mujoco.MjSpec:
    """An ``MjSpec`` of the arm with the given truths (and payload), from the MJCF file.

    ``effects``: joint ``damping``, ``frictionloss`` and ``armature`` per hinge, and rod links
    (centre of mass at L/2, inertia m L^2 / 12 about the axes across the rod) instead of the
    file's point masses. None: the file's arm (paper Table 1 structure)."""
    spec = _parsed(str(path or model_path())).copy()
    L1, L2 = true_params.L1, true_params.L2
    spec.option.gravity = [0.0, 0.0, -true_params.g]
    if timestep is not None:
        spec.option.timestep = timestep

    link1, link2 = spec.body("link1"), spec.body("link2")
    link1.mass, link1.ipos = true_params.m1, [L1, 0.0, 0.0]
    link2.pos = [L1, 0.0, 0.0]
    link2.mass, link2.ipos = true_params.m2, [L2, 0.0, 0.0]
    if effects is not None:
        _apply_effects(spec, true_params, effects)
    spec.geom("link1_geom").fromto = [0.0, 0.0, 0.0, L1, 0.0, 0.0]
    spec.geom("link2_geom").fromto = [0.0, 0.0, 0.0, L2, 0.0, 0.0]
    spec.site("elbow").pos = [L1, 0.0, 0.0]
    spec.site("tip").pos = [L2, 0.0, 0.0]

    set_spec_payload(spec, true_params, payload)
    return spec


def set_spec_payload(spec: mujoco.MjSpec, true_params: ArmParams,
                     payload: Payload | None) -> None:
    """On a spec of this arm (e.g. read from a log's model.xml), what ``apply_payload`` does
    to a compiled model: the tool site and payload body at the contact point, its mass."""
    tool = _tool_point(true_params, payload)
    spec.site("tool").pos = tool
    carried = spec.body("payload")
    carried.pos = tool
    mass = payload.mass if payload is not None else 0.0
    carried.mass = mass
    carried.inertia = [POINT_INERTIA if mass > 0 else 0.0] * 3


def _apply_effects(spec: mujoco.MjSpec, true_params: ArmParams, effects: PlantEffects) -> None:
    """Joint damping, friction loss, armature and rod links, in place on ``spec``."""
    for i, name in enumerate(("q1", "q2")):
        joint = spec.joint(name)
        joint.damping = [effects.joint_damping[i], 0.0, 0.0]  # MuJoCo 4: [linear, 0, 0]
        joint.frictionloss = effects.joint_friction[i]
        joint.armature = effects.armature[i]
    if effects.rods:
        for body, m, L in ((spec.body("link1"), true_params.m1, true_params.L1),
                           (spec.body("link2"), true_params.m2, true_params.L2)):
            across = m * L * L / 12.0  # about the rod's centre, any axis across it
            body.ipos = [0.5 * L, 0.0, 0.0]
            body.inertia = [POINT_INERTIA, across, across]


def build_model(
    true_params: ArmParams,
    *,
    payload: Payload | None = None,
    timestep: float | None = None,
    path: Path | str | None = None,
    effects: PlantEffects | None = None,
) -> mujoco.MjModel:
    """A compiled ``MjModel`` of the arm with the given truths (and payload, and effects)."""
    return build_spec(true_params, payload=payload, timestep=timestep, path=path,
                      effects=effects).compile()


#: Numeric attributes ``exact_xml`` rewrites, by element: XML attribute -> MjSpec field.
_EXACT = {"body": {"pos": "pos", "quat": "quat"},
          "inertial": {"pos": "ipos", "quat": "iquat", "mass": "mass",
                       "diaginertia": "inertia"},
          "joint": {"damping": "damping", "armature": "armature", "frictionloss": "frictionloss"},
          "site": {"pos": "pos", "quat": "quat"}}


def exact_xml(spec: mujoco.MjSpec) -> str:
    """``spec.to_xml()`` with the dynamics' numbers at full precision.

    MuJoCo writes 6 significant digits (a rod's m L^2 / 12 = 0.41666... becomes 0.416667, a
    relative error of 8e-7): a model compiled from that text is not the one simulated. This
    rewrites every body, inertial, joint and site number the builder sets, and the option's
    timestep and gravity, with the shortest text that reads back as the same double."""
    import xml.etree.ElementTree as ET

    root = ET.fromstring(spec.to_xml())

    def put(element, attr: str, value) -> None:
        if attr not in element.attrib:  # a default (e.g. 0) the writer left out
            return
        n = len(element.attrib[attr].split())
        values = np.atleast_1d(np.asarray(value, dtype=float))[:n]
        element.attrib[attr] = " ".join(_shortest(float(v)) for v in values)

    option = root.find("option")
    if option is not None:
        put(option, "timestep", spec.option.timestep)
        put(option, "gravity", spec.option.gravity)
    for element in root.iter("body"):
        body = spec.body(element.get("name", ""))
        if body is None:
            continue
        for attr, name in _EXACT["body"].items():
            put(element, attr, getattr(body, name))
        inertial = element.find("inertial")
        if inertial is not None:
            for attr, name in _EXACT["inertial"].items():
                put(inertial, attr, getattr(body, name))
    for tag, find in (("joint", spec.joint), ("site", spec.site)):
        for element in root.iter(tag):
            if "name" not in element.attrib or (item := find(element.get("name"))) is None:
                continue
            for attr, name in _EXACT[tag].items():
                put(element, attr, getattr(item, name))
    ET.indent(root)
    return ET.tostring(root, encoding="unicode") + "\n"


def _shortest(value: float) -> str:
    """The shortest text that reads back as ``value`` ("5" for 5.0, as MuJoCo writes it)."""
    text = repr(value)
    return text[:-2] if text.endswith(".0") else text


def _tool_point(true_params: ArmParams, payload: Payload | None) -> list[float]:
    """The measured point in the link-2 frame: the tip, moved by the payload's offset.

    The link-2 frame has x along the link and the hinge axis along -y, so an in-plane
    offset "across" the link (toward positive q) is world +z in the body frame.
    """
    along, across = payload.offset if payload is not None else (0.0, 0.0)
    return [true_params.L2 + along, 0.0, across]


@dataclass(frozen=True)
class ModelIds:
    """Indices into MjModel/MjData resolved once by name."""

    link1: int
    link2: int
    payload: int
    tip_site: int
    tool_site: int
    elbow_site: int
    tip_pos_adr: int
    tip_vel_adr: int
    act_tau1: int
    act_tau2: int

    @classmethod
    def of(cls, model: mujoco.MjModel) -> ModelIds:
        def sensor_adr(name: str) -> int:
            return int(model.sensor_adr[model.sensor(name).id])

        return cls(
            link1=model.body("link1").id,
            link2=model.body("link2").id,
            payload=model.body("payload").id,
            tip_site=model.site("tip").id,
            tool_site=model.site("tool").id,
            elbow_site=model.site("elbow").id,
            tip_pos_adr=sensor_adr("tip_pos"),
            tip_vel_adr=sensor_adr("tip_vel"),
            act_tau1=model.actuator("tau1").id,
            act_tau2=model.actuator("tau2").id,
        )


def apply_payload(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    true_params: ArmParams,
    payload: Payload | None,
    *,
    prefix: str = "",
) -> None:
    """Grasp (``payload``) or release (``None``) in place, keeping the state in ``data``.

    Moves the tool site and the payload body to the contact point, sets the payload mass,
    then recomputes MuJoCo's derived constants (``mj_setConst``) and the forward pass.
    ``prefix``: the names' prefix of one arm among several in the model (a batch).
    """
    site, body = model.site(prefix + "tool").id, model.body(prefix + "payload").id
    tool = np.array(_tool_point(true_params, payload))
    mass = payload.mass if payload is not None else 0.0
    model.site_pos[site] = tool
    model.body_pos[body] = tool
    model.body_mass[body] = mass
    model.body_inertia[body] = POINT_INERTIA if mass > 0 else 0.0
    qpos, qvel = data.qpos.copy(), data.qvel.copy()
    mujoco.mj_setConst(model, data)
    data.qpos[:], data.qvel[:] = qpos, qvel
    mujoco.mj_forward(model, data)



#: what only a picture needs (light, base and link capsules, elbow and tip sites, joint
#: sensors): none of it has mass or enters the dynamics
VISUAL_ONLY = {"geom": ("base", "link1_geom", "link2_geom"), "site": ("elbow", "tip"),
               "sensor": ("q1_pos", "q2_pos", "q1_vel", "q2_vel")}


def batch_model(arms: Sequence[tuple[ArmParams, Payload | None]], timestep: float
                ) -> mujoco.MjModel:
    """B of these arms side by side in one model (names prefixed ``m<b>_``), without what only
    a picture needs (``VISUAL_ONLY``), each with its own true parameters and payload.

    The B-member model is compiled once per (B, time step, gravity) from one template arm and
    cached; each member's own numbers are then written into its bodies and sites (exactly the
    fields ``build_spec`` sets from the parameters and the payload, read from a single-arm
    model so built). The caller derives the rest with ``mj_setConst``, as the compiler does."""
    model = copy.copy(_template(len(arms), float(timestep), float(arms[0][0].g)))
    for b, (arm, payload) in enumerate(arms):
        alone = build_spec(arm, payload=payload, timestep=timestep).compile()
        ids = ModelIds.of(alone)
        for name, src in (("link1", ids.link1), ("link2", ids.link2), ("payload", ids.payload)):
            dst = model.body(f"m{b}_{name}").id
            model.body_pos[dst] = alone.body_pos[src]
            model.body_mass[dst] = alone.body_mass[src]
            model.body_ipos[dst] = alone.body_ipos[src]
            model.body_inertia[dst] = alone.body_inertia[src]
        model.site_pos[model.site(f"m{b}_tool").id] = alone.site_pos[ids.tool_site]
    return model


@functools.lru_cache(maxsize=4)
@functools.cache
def _parsed(path: str) -> mujoco.MjSpec:
    """The MJCF file parsed once per process (``build_spec`` edits a copy)."""
    return mujoco.MjSpec.from_file(path)


def _template(B: int, timestep: float, g: float) -> mujoco.MjModel:
    from afsmc.arm.params import TABLE1_TRUE

    first = build_spec(TABLE1_TRUE.replace(g=g), timestep=timestep)
    for kind, names in VISUAL_ONLY.items():
        for name in names:
            first.delete(getattr(first, kind)(name))
    return side_by_side([first] * B)


def side_by_side(specs: Sequence[mujoco.MjSpec]) -> mujoco.MjModel:
    """Copies of the arms ``specs`` in one compiled model, member b's names prefixed ``m<b>_``
    (no lights; the options of the first): they never touch where contacts are off."""
    first = specs[0]
    parent = mujoco.MjSpec()
    parent.option.timestep = first.option.timestep
    parent.option.integrator = first.option.integrator
    parent.option.gravity = first.option.gravity
    parent.option.disableflags = first.option.disableflags
    parent.option.enableflags = first.option.enableflags
    parent.compiler.degree = first.compiler.degree
    for b, spec in enumerate(specs):
        child = spec.copy()
        for light in list(child.lights):
            child.delete(light)
        parent.attach(child, prefix=f"m{b}_", frame=parent.worldbody.add_frame())
    return parent.compile()
