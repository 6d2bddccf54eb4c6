"""MuJoCo Warp physics backend: every environment a world of one Warp model, on a GPU or Warp's CPU device.

One Warp model is built from the first slot's MjModel; what robots of one topology differ in (sizes, masses,
gains, joint ranges and the constants MuJoCo derives from them) and what domain randomization changes
(friction, gravity, joint dynamics, motor strength, masses, terrain) is held per world and rewritten when a
slot takes a new model. Three things MuJoCo Warp shares among worlds are made per world here:

- gravity (``opt.gravity`` is an array with one entry per world once it is given ``nworld`` entries);
- the terrain: the height fields are repeated once per world, and each world's floor points at its own
  copy through the per-world ``geom_dataid``;
- contact sensors on a site volume (the foot regions): MuJoCo Warp tests contacts against one site size for
  every world, so after each physics step this module counts them again with each world's own site size.

Robots must share everything else (the topology, the option flags, the solver): anything else that differs
is refused with the name of the field. Contact and constraint buffers are sized from the robots' collision
pairs (the most contacts MuJoCo Warp can write per pair); an overflow raises ``MetalocoError``.

Arrays go between Warp and torch without host copies (``warp.to_torch``): ``step`` returns torch tensors on
the backend's device. On a CUDA device the physics steps of one call are captured once as a CUDA graph.
"""

from __future__ import annotations

import copy
import dataclasses

import mujoco
import numpy as np
import torch

from metaloco import MetalocoError
from metaloco.sim.backend import Array, StepOutput, model_structure

try:
    import mujoco_warp as mjw
    import warp as wp
    from mujoco_warp._src.types import MJ_MAXCONPAIR, ContactType
    from mujoco_warp._src.util_misc import inside_geom
    from mujoco_warp._src.warp_util import is_array_spec
except ImportError as err:
    raise MetalocoError("the warp backend needs MuJoCo Warp: pip install 'metaloco[warp]' "
                        f"(mujoco-warp and warp-lang; {err})") from err

# Warp prints one line per compiled module (a few hundred on the first step); warnings still show.
wp.config.log_level = wp.LOG_WARNING

PER_WORLD_FIELDS = (
    "qpos0", "qpos_spring", "body_pos", "body_ipos", "body_mass", "body_subtreemass", "body_inertia",
    "body_invweight0", "jnt_range", "dof_armature", "dof_damping", "dof_frictionloss", "dof_invweight0",
    "geom_pos", "geom_size", "geom_rbound", "geom_aabb", "geom_friction", "actuator_gainprm", "actuator_biasprm",
    "actuator_forcerange", "actuator_acc0",
)
"""Model fields held per world: those generated robots and ``randomize_model`` change, derived ones included."""

# Shared fields robots may differ in without effect on the physics or the sensors the backend computes:
# dof_length only scales sleeping thresholds (sleeping is off), site_size draws sites (the contact sensors'
# sites are per world, below), hfield_data is per world; keyframes, cameras, lights and materials are unused.
_IGNORED = ("dof_length", "site_size", "hfield_data")
_IGNORED_PREFIXES = ("key_", "cam_", "light_", "mat_")

# The most contacts MuJoCo Warp writes for one geom against a plane (collision_primitive) and against a
# height field (collision_convex keeps four per pair); other pairs may give up to MJ_MAXCONPAIR.
_PLANE_CONTACTS = {int(mujoco.mjtGeom.mjGEOM_SPHERE): 1, int(mujoco.mjtGeom.mjGEOM_CAPSULE): 2,
                   int(mujoco.mjtGeom.mjGEOM_ELLIPSOID): 1, int(mujoco.mjtGeom.mjGEOM_CYLINDER): 4,
                   int(mujoco.mjtGeom.mjGEOM_BOX): 8, int(mujoco.mjtGeom.mjGEOM_MESH): 4}
_HFIELD_CONTACTS = 4

# Overflows that mean a buffer was too small (solver iteration limits are not errors).
_BUFFER_OVERFLOWS = {
    mjw.OverflowType.NEFC: "constraint rows (njmax {njmax} per world)",
    mjw.OverflowType.NJMAX_NNZ: "constraint Jacobian non-zeros",
    mjw.OverflowType.BROADPHASE: "collision candidates (nconmax {nconmax} per world)",
    mjw.OverflowType.NARROWPHASE: "contacts (nconmax {nconmax} per world)",
    mjw.OverflowType.CCD: "convex collision contacts",
    mjw.OverflowType.HFIELD: "height-field contacts",
    mjw.OverflowType.CONTACT_MATCH: "contact sensor matches",
}


def buffer_sizes(model: mujoco.MjModel, pairs: np.ndarray) -> tuple[int, int]:
    """``(nconmax, njmax)`` per world for ``model`` with collision pairs ``pairs`` (geom ids, after filtering):
    every pair's most contacts, and the constraint rows of that many contacts plus joint limits, friction loss
    on every dof, equalities and tendon limits."""
    plane, hfield = int(mujoco.mjtGeom.mjGEOM_PLANE), int(mujoco.mjtGeom.mjGEOM_HFIELD)
    nconmax = 0
    for g1, g2 in pairs:
        t1, t2 = int(model.geom_type[g1]), int(model.geom_type[g2])
        if plane in (t1, t2):
            nconmax += _PLANE_CONTACTS.get(t2 if t1 == plane else t1, MJ_MAXCONPAIR)
        elif hfield in (t1, t2):
            nconmax += _HFIELD_CONTACTS
        else:
            nconmax += MJ_MAXCONPAIR
    condim = int(model.geom_condim.max()) if model.ngeom else 1
    rows = condim if model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC else max(1, 2 * (condim - 1))
    njmax = nconmax * rows + int(model.jnt_limited.sum()) + model.nv + 6 * model.neq + model.ntendon
    return max(nconmax, 1), max(njmax, 1)


def _warp_ready(model: mujoco.MjModel) -> mujoco.MjModel:
    """A copy ``put_model`` accepts: our MJCF disables MuJoCo's automatic reset (the env detects divergence
    itself), which MuJoCo Warp refuses; Warp never resets a world on its own either."""
    m = copy.copy(model)
    m.opt.disableflags &= ~int(mujoco.mjtDisableBit.mjDSBL_AUTORESET)
    return m


@wp.kernel
def _clear_site_contacts(sensor_adr: wp.array(dtype=int), sensordata: wp.array2d(dtype=float)):
    world, k = wp.tid()
    sensordata[world, sensor_adr[k]] = 0.0


@wp.kernel
def _count_site_contacts(
    nacon: wp.array(dtype=int), contact_type: wp.array(dtype=int), contact_geom: wp.array(dtype=wp.vec2i),
    contact_pos: wp.array(dtype=wp.vec3), contact_worldid: wp.array(dtype=int), site_xpos: wp.array2d(dtype=wp.vec3),
    site_xmat: wp.array2d(dtype=wp.mat33), site_type: wp.array(dtype=int), sensor_site: wp.array(dtype=int),
    sensor_geom: wp.array(dtype=int), sensor_adr: wp.array(dtype=int), site_size: wp.array2d(dtype=wp.vec3),
    sensordata: wp.array2d(dtype=float),
):
    """MuJoCo's contact sensor with ``site=`` and ``data="found"``, with a site size per world: the contacts
    inside the site's volume that involve the sensor's geom (any geom where it names none)."""
    c, k = wp.tid()
    if c >= wp.min(nacon[0], contact_geom.shape[0]):
        return
    if not (contact_type[c] & int(ContactType.CONSTRAINT)):
        return
    geom = contact_geom[c]
    ref = sensor_geom[k]
    if ref >= 0 and geom[0] != ref and geom[1] != ref:
        return
    world = contact_worldid[c]
    site = sensor_site[k]
    if inside_geom(site_xpos[world, site], site_xmat[world, site], site_size[world, k], site_type[site],
                   contact_pos[c]):
        wp.atomic_add(sensordata, world, sensor_adr[k], 1.0)


@wp.kernel
def _store_sensors(sensordata: wp.array2d(dtype=float), substep: int, out: wp.array3d(dtype=float)):
    world, j = wp.tid()
    out[world, substep, j] = sensordata[world, j]


class MujocoWarpBackend:
    """One MuJoCo Warp model for all slots; ``control`` is (B, nsub, nu) position targets.

    ``nconmax`` and ``njmax`` (contacts and constraint rows per world) default to ``buffer_sizes`` of the
    first model's collision pairs. Inputs may be numpy arrays or torch tensors on any device; outputs are
    float32 torch tensors on ``device``.
    """

    # Torch views of Warp's arrays are made outside inference mode (the env steps in it): inference tensors
    # could not be written to afterwards outside it.
    @torch.inference_mode(False)
    def __init__(self, models: list[mujoco.MjModel], device: str | torch.device = "cpu",
                 nconmax: int | None = None, njmax: int | None = None):
        if not models:
            raise MetalocoError("the warp backend needs at least one model")
        self.num_envs = n = len(models)
        self.models = list(models)
        self.template = template = models[0]
        for m in {id(m): m for m in models[1:]}.values():  # slots share models: check each once
            _check_same_model(template, m)
        self.nq, self.nv, self.nu = template.nq, template.nv, template.nu
        wp.init()
        self.device = torch.device(device)
        if self.device.type == "cuda" and self.device.index is None:
            self.device = torch.device("cuda", torch.cuda.current_device())
        self._wp_device = wp.device_from_torch(self.device)
        # Warp runs on torch's stream, so the two need no synchronization between them.
        self._stream = wp.stream_from_torch(self.device) if self.device.type == "cuda" else None
        self._site_sensors = _site_contact_sensors(template)
        with wp.ScopedDevice(self._wp_device), wp.ScopedStream(self._stream):
            warp_model = _warp_ready(template)
            self.model_w = mjw.put_model(warp_model, batch_sizes=dict.fromkeys(PER_WORLD_FIELDS, n))
            default_con, default_j = buffer_sizes(template, self.model_w.nxn_geom_pair_filtered.numpy().reshape(-1, 2))
            self.nconmax, self.njmax = nconmax or default_con, njmax or default_j
            self.data_w = mjw.make_data(warp_model, nworld=n, nconmax=self.nconmax, njmax=self.njmax)
            # Overflows raise MetalocoError below; Warp's own printf per kernel and world would repeat them.
            self.model_w.opt.warn_overflow = 0
            # "found" counts up to contact_sensor_maxmatch matches: room for every contact of a world.
            self.model_w.opt.contact_sensor_maxmatch = self.nconmax
            self.model_w.opt.gravity = wp.array(np.tile(template.opt.gravity, (n, 1)), dtype=wp.vec3)
            self._per_world = {name: wp.to_torch(getattr(self.model_w, name)) for name in PER_WORLD_FIELDS}
            self._per_world["gravity"] = wp.to_torch(self.model_w.opt.gravity)
            if template.nhfield:
                self._per_world["hfield_data"] = self._hfields_per_world(template)
            if len(self._site_sensors):
                site, geom, adr = (wp.array(column.astype(np.int32), dtype=int) for column in self._site_sensors.T)
                self._sensor_site, self._sensor_geom, self._sensor_adr = site, geom, adr
                self._site_size = wp.zeros((n, len(self._site_sensors)), dtype=wp.vec3)
                self._per_world["site_size"] = wp.to_torch(self._site_size)
        d = self.data_w
        self._qpos, self._qvel, self._overflow = wp.to_torch(d.qpos), wp.to_torch(d.qvel), wp.to_torch(d.overflow)
        self._control_w: wp.array | None = None  # (nsub, B, nu), and its torch view below
        self._sensors_w: wp.array | None = None  # (B, nsub, nsensordata)
        self._control = self._sensors = None
        self._graph = None
        self.set_models(torch.arange(n), self.models)

    # ---- the PhysicsBackend interface -------------------------------------------------------------------
    def model(self, env_id: int) -> mujoco.MjModel:
        return self.models[env_id]

    def set_models(self, env_ids: Array, models: list[mujoco.MjModel]) -> None:
        ids = self._index(env_ids)
        for m in models:
            _check_same_sizes(self.template, m)
        for i, m in zip(ids.tolist(), models):
            self.models[i] = m
        values = {name: [getattr(m, name) for m in models] for name in PER_WORLD_FIELDS}
        values["gravity"] = [m.opt.gravity for m in models]
        if "site_size" in self._per_world:
            values["site_size"] = [m.site_size[self._site_sensors[:, 0]] for m in models]
        if "hfield_data" in self._per_world:
            values["hfield_data"] = [m.hfield_data for m in models]
        for name, rows in values.items():
            view = self._per_world[name]
            view[ids] = torch.as_tensor(np.stack(rows), dtype=view.dtype).reshape(len(models), *view.shape[1:]).to(
                self.device)

    def set_state(self, env_ids: Array, qpos: Array, qvel: Array) -> None:
        ids = self._index(env_ids)
        self._qpos[ids] = torch.as_tensor(qpos).to(self.device, torch.float32)
        self._qvel[ids] = torch.as_tensor(qvel).to(self.device, torch.float32)

    @property
    def qpos(self) -> torch.Tensor:
        return self._qpos

    @property
    def qvel(self) -> torch.Tensor:
        return self._qvel

    def step(self, control: Array) -> StepOutput:
        control = torch.as_tensor(control).to(self.device, torch.float32)
        nsub = control.shape[1]
        if self._control_w is None or self._control_w.shape[0] != nsub:
            self._allocate(nsub)
        self._control.copy_(control.transpose(0, 1))
        with wp.ScopedDevice(self._wp_device), wp.ScopedStream(self._stream):
            if self._graph is not None:
                wp.capture_launch(self._graph)
            else:
                self._substeps(nsub)
                if self._stream is not None:
                    # Captured after the first call (which compiled every kernel); replayed from the next call.
                    with wp.ScopedCapture(stream=self._stream) as capture:
                        self._substeps(nsub)
                    self._graph = capture.graph
        self._check_overflow()
        return StepOutput(self._qpos.clone(), self._qvel.clone(), self._sensors)

    # ---- internals --------------------------------------------------------------------------------------
    @torch.inference_mode(False)
    def _allocate(self, nsub: int) -> None:
        """Buffers for calls of ``nsub`` physics steps: the controls and every step's sensors."""
        with wp.ScopedDevice(self._wp_device):
            self._control_w = wp.zeros((nsub, self.num_envs, self.nu), dtype=float)
            self._sensors_w = wp.zeros((self.num_envs, nsub, self.template.nsensordata), dtype=float)
        self._control, self._sensors = wp.to_torch(self._control_w), wp.to_torch(self._sensors_w)
        self._graph = None

    def _substeps(self, nsub: int) -> None:
        m, d = self.model_w, self.data_w
        # mujoco.rollout starts every call without warm start; so does this, to step alike.
        d.qacc_warmstart.zero_()
        for s in range(nsub):
            wp.copy(d.ctrl, self._control_w[s])
            mjw.step(m, d)
            if len(self._site_sensors):
                k = len(self._site_sensors)
                wp.launch(_clear_site_contacts, dim=(self.num_envs, k), inputs=[self._sensor_adr, d.sensordata])
                wp.launch(_count_site_contacts, dim=(d.naconmax, k), inputs=[
                    d.nacon, d.contact.type, d.contact.geom, d.contact.pos, d.contact.worldid, d.site_xpos,
                    d.site_xmat, m.site_type, self._sensor_site, self._sensor_geom, self._sensor_adr,
                    self._site_size, d.sensordata])
            wp.launch(_store_sensors, dim=(self.num_envs, self.template.nsensordata),
                      inputs=[d.sensordata, s, self._sensors_w])

    def _check_overflow(self) -> None:
        mask = sum(int(flag) for flag in _BUFFER_OVERFLOWS)
        if not bool((self._overflow & mask).any()):
            return
        bits = 0
        for value in self._overflow.unique().tolist():
            bits |= value
        full = [text.format(nconmax=self.nconmax, njmax=self.njmax)
                for flag, text in _BUFFER_OVERFLOWS.items() if bits & flag]
        raise MetalocoError(f"MuJoCo Warp ran out of room for {', '.join(full)}; pass larger nconmax / njmax "
                            "to MujocoWarpBackend (their defaults come from buffer_sizes)")

    def _hfields_per_world(self, template: mujoco.MjModel) -> torch.Tensor:
        """Repeat the height fields once per world and point each world's height-field geoms at its own copies;
        returns the (nworld, nhfielddata) torch view of the heights."""
        m, n, h = self.model_w, self.num_envs, template.nhfield
        size = template.nhfielddata
        m.hfield_data = wp.array(np.tile(template.hfield_data, n).astype(np.float32), dtype=float)
        m.hfield_adr = wp.array((np.arange(n)[:, None] * size + template.hfield_adr).ravel().astype(np.int32),
                                dtype=int)
        m.hfield_nrow = wp.array(np.tile(template.hfield_nrow, n).astype(np.int32), dtype=int)
        m.hfield_ncol = wp.array(np.tile(template.hfield_ncol, n).astype(np.int32), dtype=int)
        m.hfield_size = wp.array(np.tile(template.hfield_size, (n, 1)).astype(np.float32), dtype=wp.vec4)
        dataid = np.tile(template.geom_dataid, (n, 1))
        hfield_geoms = template.geom_type == mujoco.mjtGeom.mjGEOM_HFIELD
        dataid[:, hfield_geoms] += (np.arange(n) * h)[:, None]
        m.geom_dataid = wp.array(dataid.astype(np.int32), dtype=int)
        return wp.to_torch(m.hfield_data).view(n, size)

    def _index(self, env_ids: Array) -> torch.Tensor:
        return torch.as_tensor(env_ids).to(self.device, torch.long)


def _site_contact_sensors(model: mujoco.MjModel) -> np.ndarray:
    """(site, geom or -1, sensordata address) of the contact sensors on a site volume; refuses the kinds the
    backend does not count itself (they would use one site size for every world)."""
    rows = []
    site, geom, unknown = int(mujoco.mjtObj.mjOBJ_SITE), int(mujoco.mjtObj.mjOBJ_GEOM), int(mujoco.mjtObj.mjOBJ_UNKNOWN)
    found = 1 << int(mujoco.mjtConDataField.mjCONDATA_FOUND)
    for s in range(model.nsensor):
        if model.sensor_type[s] != int(mujoco.mjtSensor.mjSENS_CONTACT) or model.sensor_objtype[s] != site:
            continue
        ref = int(model.sensor_reftype[s])
        if model.sensor_intprm[s, 0] != found or model.sensor_dim[s] != 1 or ref not in (unknown, geom):
            name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_SENSOR, s)
            raise MetalocoError(f"contact sensor '{name}' on a site: the warp backend supports data=\"found\" "
                                "with one slot against a geom or anything")
        rows.append((model.sensor_objid[s], model.sensor_refid[s] if ref == geom else -1, model.sensor_adr[s]))
    return np.array(rows, dtype=np.int64).reshape(-1, 3)


def _check_same_sizes(template: mujoco.MjModel, m: mujoco.MjModel) -> None:
    if model_structure(m) != model_structure(template):
        raise MetalocoError("robots of different topology (bodies, joints, geoms, sites or sensors): the warp backend "
                            "steps robots of one topology in one model")


def shared_fields() -> list[str]:
    """The Warp model's array fields that hold one value for every world and come from the MjModel."""
    return [f.name for f in dataclasses.fields(mjw.Model)
            if is_array_spec(f.type) and f.name not in PER_WORLD_FIELDS and f.name not in _IGNORED
            and not f.name.startswith(_IGNORED_PREFIXES)]


def _check_same_model(template: mujoco.MjModel, m: mujoco.MjModel) -> None:
    """Refuse ``m`` unless it differs from ``template`` only in per-world fields."""
    _check_same_sizes(template, m)
    for name in shared_fields():
        a, b = getattr(template, name, None), getattr(m, name, None)
        if isinstance(a, np.ndarray) and not np.array_equal(a, b):
            raise MetalocoError(f"robots differ in {name}, which MuJoCo Warp shares among worlds: the warp backend "
                                "steps robots of one topology that differ only in " + ", ".join(PER_WORLD_FIELDS))
    for f in dataclasses.fields(mjw.Option):
        a, b = getattr(template.opt, f.name, None), getattr(m.opt, f.name, None)
        if f.name != "gravity" and a is not None and not np.array_equal(a, b):
            raise MetalocoError(f"robots differ in the simulation option {f.name}; the warp backend needs one")
