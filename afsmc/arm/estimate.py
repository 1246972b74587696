"""The true and the nominal (mis-estimated) model of any arm: its MJCF, edited through MjSpec.

``arm_spec`` builds the plant's model of an ``ArmSource`` (the file, a payload at the tool, the
time step) and, with a ``Misestimate``, the controller's model: the same MJCF with every body's
mass and inertia scaled (globally and per body), lengths scaled (body, site and geom positions
and the centres of mass: the Jacobian of the nominal model is wrong, as in the paper), centres
of mass moved, and the payload the controller believes it holds. The inertials are first made
explicit from the compiled file, so an MJCF whose inertia MuJoCo derives from its geoms is
scaled as compiled, not re-derived.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from afsmc.arm.chain import ArmError, ArmSource
from afsmc.arm.params import PlantEffects

__all__ = ["PAYLOAD_BODY", "POINT_INERTIA", "Misestimate", "Payload3", "arm_spec",
           "explicit_inertials", "place_payload", "set_payload"]

PAYLOAD_BODY = "afsmc_payload"
POINT_INERTIA = 1e-9  # kg m^2: a point mass that MuJoCo accepts as a body inertia


@dataclass(frozen=True)
class Payload3:
    """A mass ``mass`` (kg) held at ``offset`` (m) from the tool, in the tool frame: a point,
    or with ``size`` (m) a solid box of those edges along the tool frame's x, y, z, centred
    at the offset (its rotational inertia matters once the tool turns)."""

    mass: float
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    size: tuple[float, float, float] | None = None

    def describe(self) -> str:
        o = self.offset
        box = "" if self.size is None else " ({:g} x {:g} x {:g} m box)".format(*self.size)
        return f"{self.mass:g} kg{box} at ({o[0]:g}, {o[1]:g}, {o[2]:g}) m in the tool frame"

    def inertia(self) -> np.ndarray:
        """The principal inertia (kg m^2) about its centre, along the tool frame's axes: a
        solid box's m (b^2 + c^2) / 12 ...; a point's ``POINT_INERTIA`` (0 when empty)."""
        if self.mass <= 0.0:
            return np.zeros(3)
        if self.size is None:
            return np.full(3, POINT_INERTIA)
        a, b, c = (float(v) for v in self.size)
        return np.maximum(self.mass / 12.0 * np.array([b * b + c * c, a * a + c * c,
                                                       a * a + b * b]), POINT_INERTIA)


@dataclass(frozen=True)
class Misestimate:
    """The controller's model error: global ``mass_scale``, ``inertia_scale`` (on top of the
    mass scale) and ``length_scale``; per body name ``body_mass_scale``, ``body_inertia_scale``,
    ``body_length_scale`` (on top of the global ones: a body's lengths are those measured in its
    frame, its children's positions, its centre of mass, its sites and geoms, so a link's
    length is its body's) and ``com_offset`` (m, body frame); ``payload`` it believes it
    holds."""

    mass_scale: float = 1.0
    inertia_scale: float = 1.0
    length_scale: float = 1.0
    body_mass_scale: tuple[tuple[str, float], ...] = ()
    com_offset: tuple[tuple[str, tuple[float, float, float]], ...] = ()
    payload: Payload3 | None = None
    body_length_scale: tuple[tuple[str, float], ...] = ()
    body_inertia_scale: tuple[tuple[str, float], ...] = ()


def explicit_inertials(spec: mujoco.MjSpec, model: mujoco.MjModel) -> None:
    """Write the compiled mass, centre of mass, orientation and principal inertia of every body
    into ``spec`` as explicit inertials (in place)."""
    for body in spec.bodies[1:]:
        i = model.body(body.name).id
        body.explicitinertial = True
        body.mass = float(model.body_mass[i])
        body.ipos = model.body_ipos[i].copy()
        body.iquat = model.body_iquat[i].copy()
        body.inertia = model.body_inertia[i].copy()
        body.fullinertia = [np.nan] * 6


def _tool_frame(spec: mujoco.MjSpec, source: ArmSource):
    """(parent body spec, position, orientation) of the tool in its body's frame."""
    site = spec.site(source.tool)
    if site is not None:
        return site.parent, np.array(site.pos, float), np.array(site.quat, float)
    body = spec.body(source.tool)
    if body is None:
        raise ArmError(f"{source.mjcf}: tool {source.tool!r} is neither a site nor a body")
    return body, np.zeros(3), np.array([1.0, 0.0, 0.0, 0.0])


def set_payload(spec: mujoco.MjSpec, source: ArmSource, payload: Payload3 | None) -> None:
    """Put (or empty) the payload body at the tool: a point mass at the offset in the tool
    frame. The body is always there (mass 0 when empty) so a grasp edits a compiled model."""
    parent, pos, quat = _tool_frame(spec, source)
    body = spec.body(PAYLOAD_BODY)
    if body is None:
        body = parent.add_body(name=PAYLOAD_BODY)
        body.explicitinertial = True
    offset = np.zeros(3) if payload is None else np.asarray(payload.offset, float)
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, quat / np.linalg.norm(quat))
    body.pos = pos + rot.reshape(3, 3) @ offset
    body.quat = quat / np.linalg.norm(quat)  # the tool frame's axes: a box's inertia in them
    body.mass = 0.0 if payload is None else float(payload.mass)
    body.ipos = [0.0, 0.0, 0.0]
    body.inertia = np.zeros(3) if payload is None else payload.inertia()


def _triangle(inertia: np.ndarray) -> np.ndarray:
    """Principal inertias scaled from a body on the boundary of the triangle inequality (a
    planar body: A + C = B, as the PUMA's link3) kept on it: rounding the product can leave one
    an ulp above the sum of the other two, which MuJoCo refuses."""
    a, b, c = (float(v) for v in inertia)
    return np.array([min(a, b + c), min(b, a + c), min(c, a + b)])


def add_joint_effects(spec: mujoco.MjSpec, joints: tuple[str, ...], effects: PlantEffects
                      ) -> None:
    """Add the true arm's joint effects (one value per driven joint, in ``joints``' order) to
    what the file declares: viscous damping, friction loss and armature."""
    for i, name in enumerate(joints):
        joint = spec.joint(name)
        joint.damping = [float(joint.damping[0]) + effects.joint_damping[i], 0.0, 0.0]
        joint.frictionloss = float(joint.frictionloss) + effects.joint_friction[i]
        joint.armature = float(joint.armature) + effects.armature[i]


def arm_spec(source: ArmSource, *, payload: Payload3 | None = None,
             misestimate: Misestimate | None = None, timestep: float | None = None
             ) -> mujoco.MjSpec:
    """The MJCF of ``source`` as an MjSpec: the file with the payload body at the tool (and,
    with ``misestimate``, the controller's model of it: ``payload`` is then ignored for the
    misestimate's own)."""
    try:
        spec = mujoco.MjSpec.from_file(str(source.mjcf))
    except ValueError as exc:
        raise ArmError(f"{source.mjcf}: MuJoCo cannot read it: {' '.join(str(exc).split())}"
                       ) from None
    folder = source.mjcf.resolve().parent  # so the text of the spec finds its files anywhere
    spec.meshdir = str(folder / spec.meshdir)
    spec.texturedir = str(folder / spec.texturedir)
    if timestep is not None:
        spec.option.timestep = timestep
    if misestimate is None:
        set_payload(spec, source, payload)
        return spec
    e = misestimate
    explicit_inertials(spec, spec.compile())
    names = {b.name for b in spec.bodies}
    for name, _ in (*e.body_mass_scale, *e.com_offset, *e.body_length_scale,
                    *e.body_inertia_scale):
        if name not in names:
            raise ArmError(f"nominal: no body named {name!r} in {source.mjcf}")
    per_body = dict(e.body_mass_scale)
    offsets = dict(e.com_offset)
    lengths, inertias = dict(e.body_length_scale), dict(e.body_inertia_scale)

    def scale_in(body) -> float:
        """The length scale of what is measured in ``body``'s frame (the world's: global)."""
        return e.length_scale * lengths.get(body.name, 1.0)

    for body in spec.bodies[1:]:
        k = e.mass_scale * per_body.get(body.name, 1.0)
        L = scale_in(body)
        body.pos = np.array(body.pos) * scale_in(body.parent)
        body.ipos = np.array(body.ipos) * L + np.asarray(offsets.get(body.name, (0, 0, 0)))
        body.mass = body.mass * k
        body.inertia = _triangle(np.array(body.inertia) * k * e.inertia_scale
                                 * inertias.get(body.name, 1.0) * L * L)
    for site in spec.sites:
        site.pos = np.array(site.pos) * scale_in(site.parent)
    for geom in spec.geoms:
        L = scale_in(geom.parent)
        geom.pos = np.array(geom.pos) * L
        if not np.isnan(geom.fromto[0]):
            geom.fromto = np.array(geom.fromto) * L
    set_payload(spec, source, e.payload)
    return spec


def place_payload(model: mujoco.MjModel, data: mujoco.MjData, tool: str,
                  payload: Payload3 | None, *, prefix: str = "") -> None:
    """Grasp (``payload``) or release (None) on a compiled model in place, keeping the state:
    the payload body moves to the offset in the tool frame and takes the mass, as
    ``set_payload`` does on a spec; then MuJoCo's derived constants and the forward pass.
    ``prefix``: the names' prefix of one arm among several in the model (a batch)."""
    body = model.body(prefix + PAYLOAD_BODY).id
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, prefix + tool)
    pos, quat = ((model.site_pos[site], model.site_quat[site]) if site >= 0
                 else (np.zeros(3), np.array([1.0, 0.0, 0.0, 0.0])))
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, quat)
    offset = np.zeros(3) if payload is None else np.asarray(payload.offset, float)
    model.body_pos[body] = pos + rot.reshape(3, 3) @ offset
    model.body_quat[body] = quat
    model.body_mass[body] = 0.0 if payload is None else float(payload.mass)
    model.body_inertia[body] = np.zeros(3) if payload is None else payload.inertia()
    qpos, qvel = data.qpos.copy(), data.qvel.copy()
    mujoco.mj_setConst(model, data)
    data.qpos[:], data.qvel[:] = qpos, qvel
    mujoco.mj_forward(model, data)
