"""Offscreen MuJoCo images of the arm in logged states: still frames, a strip figure and an optional video.

The model is rebuilt from the log's resolved scenario (``scenario_yaml``) and arm file (the built-in or file whose
SHA-256 the log records, else the file text it holds) with :func:`tvblf_cli.sim.driver.build_plant`, so it is the
plant that ran, disturbance bodies included. Each frame sets ``qpos`` from ``state/q`` at the logged
time nearest the requested one and calls ``mj_forward``. A dragged object that is a body of the plant (``drag`` with
``model: body``) is put where the log says it was (``disturbance/object_position`` and ``object_quaternion``), its
rope shown while the window is open; the force model's object, which the physics does not have, is drawn trailing
the flange.

The stage is adjusted for pictures only (no effect on any simulation): a floor large enough to fill the view, softer
lights, a light background where no geometry is hit, and a camera that frames the arm over all rendered states.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from tvblf_cli.errors import LogFormatError, TvblfError
from tvblf_cli.logs.targets import atomic_target

if TYPE_CHECKING:  # pragma: no cover
    import mujoco

    from tvblf_cli.logs import RunLog

AUTO_CAMERA = "auto"
DEFAULT_SIZE = (1280, 960)
BACKGROUND_TOP = np.array([206, 216, 228], dtype=float)
BACKGROUND_BOTTOM = np.array([244, 246, 248], dtype=float)
GHOST_RGBA = (0.15, 0.55, 0.95, 0.2)
PATH_RGBA = (0.90, 0.35, 0.05, 0.9)
"""The desired flange path (``tvblf render --path``): a thin orange line through the scene."""
PATH_SEGMENTS = 400
"""Most segments the drawn path has (evenly spaced in time over the run)."""
PATH_WIDTH = 0.004
"""Radius (m) of the path's capsules."""
FLOOR_HALF_SIZE = 150.0
"""The floor is enlarged for pictures so that it fills the view up to the horizon."""


def ensure_gl_backend() -> None:
    """Pick EGL (headless) when no display is set; must run before mujoco is imported."""
    if not os.environ.get("DISPLAY") and not os.environ.get("MUJOCO_GL"):
        os.environ["MUJOCO_GL"] = "egl"


@dataclass
class Frame:
    time: float
    """The logged time shown (nearest to the one asked for)."""
    requested: float
    image: np.ndarray
    """(height, width, 3) uint8."""
    active: tuple[str, ...] = ()
    """Labels of the disturbance windows active at ``time``."""


PAYLOAD_BODY = "tvblf_payload_{index}"
"""Name of the body a ``payload`` disturbance adds at the flange (tvblf_cli.sim.disturbances.spec_edit)."""
FLANGE_SITE = "flange"
ROPE_TENDON = "tvblf_drag_rope"
HIDDEN_GROUP = 5
"""A tendon group the renderer does not draw (a transparent tendon would still cast its shadow)."""
"""The rope of a ``drag`` with ``model: body`` (tvblf_cli.sim.disturbances.drag_body)."""
DRAG_RGBA = (0.55, 0.38, 0.22, 1.0)
ROPE_RGBA = (0.15, 0.15, 0.15, 1.0)
DRAG_TRAIL = 0.35
"""Horizontal distance (m) the drawn drag object trails behind the flange, against its horizontal velocity."""


@dataclass(frozen=True)
class Prop:
    """A disturbance with something to show: a payload (a body of the model) or a dragged object (drawn)."""

    kind: str
    index: int
    start: float
    end: float
    mass: float
    model: str = "force"
    """For a drag: 'force' (the object is drawn, trailing the flange) or 'body' (a body of the plant, posed from the
    log)."""

    def active(self, t: float) -> bool:
        return self.start <= t < self.end


def scene_props(attrs: dict[str, Any]) -> list[Prop]:
    """The payloads and dragged objects of the log's resolved scenario (``disturbances`` entries, in order)."""
    import yaml

    try:
        scenario = yaml.safe_load(str(attrs.get("scenario_yaml", ""))) or {}
    except yaml.YAMLError:
        return []
    entries = scenario.get("disturbances") if isinstance(scenario, dict) else None
    props = []
    for i, entry in enumerate(entries if isinstance(entries, list) else []):
        if not isinstance(entry, dict) or entry.get("kind") not in ("payload", "drag"):
            continue
        try:
            start = float(entry.get("start") or 0.0)
            end = math.inf if entry.get("end") is None else float(entry["end"])
            mass = float(entry.get("mass") or 0.0)
        except (TypeError, ValueError):
            continue
        props.append(Prop(str(entry["kind"]), i, start, end, mass, str(entry.get("model") or "force")))
    return props


def _cube_half(mass: float) -> float:
    """Half the side of an aluminium cube of this mass (for looks only, as the payload's box)."""
    return 0.5 * (max(mass, 0.1) / 2700.0) ** (1.0 / 3.0)


def _drag_box(model: Any, data: Any, flange: int, prop: Prop, trail: np.ndarray) -> tuple[np.ndarray, float, np.ndarray]:
    """Centre and half size of the drawn dragged object, and the trailing direction used (kept while the flange
    barely moves). ``data`` must hold positions and velocities after mj_forward."""
    import mujoco

    jac = np.zeros((3, model.nv))
    mujoco.mj_jacSite(model, data, jac, None, flange)
    v = (jac @ data.qvel)[:2]
    if np.linalg.norm(v) > 0.02:
        trail = -v / np.linalg.norm(v)
    half = _cube_half(prop.mass)
    site = data.site_xpos[flange]
    return np.array([site[0] + DRAG_TRAIL * trail[0], site[1] + DRAG_TRAIL * trail[1], half]), half, trail


LOG_DATASETS = ("time", "state/q", "state/dq", "reference/q")
"""What rendering reads of a log, and, where the log has them, the dragged body's pose:"""
OBJECT_DATASETS = ("disturbance/object_position", "disturbance/object_quaternion")


def datasets_to_read(path: Path) -> tuple[str, ...]:
    """LOG_DATASETS, plus OBJECT_DATASETS if the log holds them (a run with a dragged body), and the desired flange
    path (task/flange_pos_d, for --path) when there."""
    import h5py

    try:
        with h5py.File(path, "r") as fh5:
            return LOG_DATASETS + tuple(name for name in (*OBJECT_DATASETS, "task/flange_pos_d") if name in fh5)
    except OSError:  # not a readable HDF5 file: read_log says so in its own words
        return LOG_DATASETS


def logged_positions(log: "RunLog", model: "mujoco.MjModel") -> np.ndarray:
    """The model's joint positions at every logged row: the arm's from ``state/q``; a dragged body's free joint from
    its logged position and orientation; anything else at the model's initial value."""
    q = log["state/q"]
    if "disturbance/object_position" not in log.data:
        return q
    from tvblf_cli.sim.disturbances.drag_body import object_ids

    adr = object_ids(model).qpos
    full = np.tile(model.qpos0, (len(q), 1))
    full[:, : q.shape[1]] = q
    full[:, adr:adr + 3] = log["disturbance/object_position"]
    full[:, adr + 3:adr + 7] = log["disturbance/object_quaternion"]
    return full


def parse_times(text: str) -> list[float]:
    """'4.5,9,14' -> [4.5, 9.0, 14.0]; one-line error on anything else."""
    values = []
    for part in text.split(","):
        part = part.strip()
        if not part:
            continue
        try:
            value = float(part)
        except ValueError:
            raise TvblfError(f"--times: {part!r} is not a number; give seconds separated by commas, e.g. 4.5,9,14") from None
        if not math.isfinite(value):
            raise TvblfError(f"--times: {part!r} is not a finite time in seconds")
        values.append(value)
    if not values:
        raise TvblfError("--times: no time given; e.g. --times 4.5,9,14")
    return values


def default_times(log: "RunLog") -> list[float]:
    """The first, middle and last logged instants inside [start, end) of the first disturbance window that opens
    or closes inside the run, else four evenly spaced times over the run."""
    from tvblf_cli.figures import disturbance_windows

    t = log.time
    t0, t1 = float(t[0]), float(t[-1])
    windows = [w for w in disturbance_windows(log.attrs) if t0 < w.start < t1 or t0 < w.end < t1]
    if windows:
        w = windows[0]
        inside = t[(t >= w.start) & (t < w.end)]
        if inside.size:
            first, last = float(inside[0]), float(inside[-1])
            return [first, 0.5 * (first + last), last]
    return [float(x) for x in np.linspace(t0, t1, 4)]


def nearest_rows(time: np.ndarray, times: Sequence[float], where: str) -> list[int]:
    """Row indices of the logged times nearest each requested time; times outside the log are an error."""
    t0, t1 = float(time[0]), float(time[-1])
    step = float(np.median(np.diff(time))) if len(time) > 1 else 0.0
    rows = []
    for value in times:
        if value < t0 - step or value > t1 + step:
            raise TvblfError(f"--times: {value:g} s is outside the log's time range {t0:g}..{t1:g} s ({where})")
        k = int(np.clip(np.searchsorted(time, value), 1, len(time) - 1)) if len(time) > 1 else 0
        if len(time) > 1 and abs(time[k - 1] - value) <= abs(time[k] - value):
            k -= 1
        rows.append(k)
    return rows


def model_from_log(log: "RunLog") -> "mujoco.MjModel":
    """The plant that produced the log, rebuilt from its resolved scenario."""
    from tvblf_cli.errors import ScenarioError
    from tvblf_cli.logs.provenance import arm_of_log
    from tvblf_cli.scenario import load_scenario_text
    from tvblf_cli.sim.driver import build_plant

    try:
        scenario = load_scenario_text(str(log.attrs["scenario_yaml"]), where=f"{log.path} (scenario_yaml)")
        arm = arm_of_log(log.attrs, scenario.robot.joints, where=str(log.path))
        model = build_plant(scenario, arm).model
    except (ScenarioError, ValueError) as exc:
        raise LogFormatError(f"{log.path}: cannot rebuild the model from the log's scenario: {exc}") from None
    if model.nq < log["state/q"].shape[1]:
        raise LogFormatError(f"{log.path}: the model has {model.nq} positions but the log {log['state/q'].shape[1]}")
    return model


def stage(model: "mujoco.MjModel", width: int, height: int, quality: str = "still") -> None:
    """Adjust the compiled model's visual options for pictures (rendering only).

    ``quality`` 'still' uses 4x multisampling and a 4096 shadow map; 'video' 2x and 2048 (software OpenGL renders
    a 1280 x 960 still in about 0.7 s on one core, a 640 x 480 video frame in about 0.1 s).
    """
    import mujoco

    model.vis.global_.offwidth = max(int(model.vis.global_.offwidth), width)
    model.vis.global_.offheight = max(int(model.vis.global_.offheight), height)
    model.vis.quality.shadowsize = 4096 if quality == "still" else 2048
    model.vis.quality.offsamples = 4 if quality == "still" else 2
    model.vis.headlight.ambient[:] = 0.28
    model.vis.headlight.diffuse[:] = 0.32
    model.vis.headlight.specular[:] = 0.05
    if model.nlight:
        model.light_diffuse[0] = 0.55
        model.light_castshadow[0] = True
        model.light_diffuse[1:] = 0.22
        model.light_castshadow[1:] = False
        model.light_specular[:] = 0.1
    plane = int(mujoco.mjtGeom.mjGEOM_PLANE)
    for g in range(model.ngeom):
        if model.geom_type[g] == plane and model.geom_bodyid[g] == 0:
            old = model.geom_size[g, :2].copy()
            model.geom_size[g, :2] = FLOOR_HALF_SIZE
            mat = model.geom_matid[g]
            if mat >= 0 and old[0] > 0:
                model.mat_texrepeat[mat] *= FLOOR_HALF_SIZE / old[0]  # keep the checker size
                model.mat_reflectance[mat] = 0.0
                model.mat_specular[mat] = 0.05
    model.vis.map.zfar = max(float(model.vis.map.zfar), 3 * FLOOR_HALF_SIZE / max(float(model.stat.extent), 1e-6))


def _robot_geoms(model: "mujoco.MjModel") -> np.ndarray:
    """Geoms that belong to bodies other than the world (what the camera must frame)."""
    return np.flatnonzero(model.geom_bodyid > 0)


def _camera_axes(azimuth: float, elevation: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Forward, right and up unit vectors of a MuJoCo free camera (it sits at lookat - distance * forward)."""
    az, el = math.radians(azimuth), math.radians(elevation)
    forward = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
    up = np.array([-math.sin(el) * math.cos(az), -math.sin(el) * math.sin(az), math.cos(el)])
    right = np.cross(forward, up)
    return forward, right, up


def frame_camera(model: "mujoco.MjModel", qs: Sequence[np.ndarray], azimuth: float = 142.0,
                 elevation: float = -28.0, aspect: float = 4 / 3, fill: float = 0.88,
                 times: Sequence[float] | None = None, props: Sequence[Prop] = (),
                 dqs: Sequence[np.ndarray] | None = None) -> "mujoco.MjvCamera":
    """A free camera looking at the arm from the front-right, as close as lets every given state fit the frame.

    Every geom of a non-world body is bounded by its sphere (``geom_rbound``), as is the drawn dragged object where
    it is active; the camera is centred on their projected extent and moved back until all of them lie inside
    ``fill`` of the field of view.
    """
    import mujoco

    data = mujoco.MjData(model)
    geoms = _robot_geoms(model)
    flange = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, FLANGE_SITE)
    trail = np.array([-1.0, 0.0])
    points, radii = [], []
    for i, q in enumerate(qs):
        data.qpos[: len(q)] = q
        mujoco.mj_forward(model, data)
        points.append(data.geom_xpos[geoms].copy())
        radii.append(model.geom_rbound[geoms].copy())
        t = times[i] if times is not None else None
        for prop in props:
            if prop.kind == "drag" and prop.model == "force" and flange >= 0 and t is not None and prop.active(t):
                if dqs is not None:
                    data.qvel[: len(dqs[i])] = dqs[i]
                center, half, trail = _drag_box(model, data, flange, prop, trail)
                points.append(center[None, :])
                radii.append(np.array([half * math.sqrt(3)]))
    pts = np.concatenate(points) if points else np.zeros((1, 3))
    rad = np.concatenate(radii) if radii else np.zeros(1)
    forward, right, up = _camera_axes(azimuth, elevation)
    center = 0.5 * ((pts - rad[:, None]).min(axis=0) + (pts + rad[:, None]).max(axis=0))
    rel = pts - center
    x, y = rel @ right, rel @ up
    center = center + right * 0.5 * ((x + rad).max() + (x - rad).min()) + up * 0.5 * ((y + rad).max() + (y - rad).min())
    rel = pts - center
    x, y, z = rel @ right, rel @ up, rel @ forward
    fovy = math.radians(float(model.vis.global_.fovy))
    tan_v = math.tan(fovy / 2) * fill
    tan_h = math.tan(fovy / 2) * aspect * fill
    distance = float(np.max(np.maximum((np.abs(x) + rad) / tan_h, (np.abs(y) + rad) / tan_v) - z))
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.lookat[:] = center
    cam.azimuth = azimuth
    cam.elevation = elevation
    cam.distance = max(distance, 0.1)
    return cam


class Scene:
    """A renderer for one model with the staged look, the framing camera and an optional ghost of the reference."""

    def __init__(self, model: "mujoco.MjModel", width: int, height: int, camera: Any, ghost: bool = False,
                 quality: str = "still", props: Sequence[Prop] = (), path: np.ndarray | None = None) -> None:
        import mujoco

        self.path = None if path is None else _path_points(path)
        stage(model, width, height, quality)
        self.props = list(props)
        self._payload_geoms: dict[int, np.ndarray] = {}
        for prop in self.props:
            if prop.kind == "payload":
                body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, PAYLOAD_BODY.format(index=prop.index))
                if body >= 0:
                    self._payload_geoms[prop.index] = np.flatnonzero(model.geom_bodyid == body)
        self._flange = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, FLANGE_SITE)
        self._trail = np.array([-1.0, 0.0])
        self._ropes = {prop.index: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_TENDON, ROPE_TENDON)
                       for prop in self.props if prop.kind == "drag" and prop.model == "body"}
        for rope in self._ropes.values():
            if rope >= 0:
                model.tendon_rgba[rope, 3] = 1.0  # the plant keeps it transparent until tied
        self.model = model
        self.data = mujoco.MjData(model)
        self.ghost_data = mujoco.MjData(model) if ghost else None
        self.camera = camera
        self.width, self.height = width, height
        self.renderer = mujoco.Renderer(model, height=height, width=width)
        self.option = mujoco.MjvOption()
        self.option.tendongroup[HIDDEN_GROUP] = 0
        self._background = _gradient(height, width)
        self._background_seen: bool | None = None

    def render(self, q: np.ndarray, q_ref: np.ndarray | None = None, dq: np.ndarray | None = None,
               t: float | None = None) -> np.ndarray:
        """The arm at joint positions ``q`` (velocities ``dq`` orient a dragged object), props active at ``t``."""
        import mujoco

        m, d = self.model, self.data
        d.qpos[: len(q)] = q
        if dq is not None:
            d.qvel[: len(dq)] = dq
        for prop in self.props:  # a payload is shown only while it is carried
            geoms = self._payload_geoms.get(prop.index)
            if geoms is not None and geoms.size:
                m.geom_rgba[geoms, 3] = 1.0 if t is not None and prop.active(t) else 0.0
            rope = self._ropes.get(prop.index, -1)
            if rope >= 0:  # the dragged body lies there all along; its rope is tied (and shown) during the window
                m.tendon_group[rope] = 0 if t is not None and prop.active(t) else HIDDEN_GROUP
        mujoco.mj_forward(m, d)
        self.renderer.update_scene(d, camera=self.camera, scene_option=self.option)
        if t is not None and self._flange >= 0:
            for prop in self.props:
                if prop.kind == "drag" and prop.model == "force" and prop.active(t):
                    self._draw_drag(prop)
        if self.path is not None:
            self._draw_path()
        if self.ghost_data is not None and q_ref is not None:
            g = self.ghost_data
            g.qpos[: len(q_ref)] = q_ref
            g.qpos[len(q_ref):] = d.qpos[len(q_ref):]  # other bodies (a dragged object) where they really are
            mujoco.mj_forward(m, g)
            scn = self.renderer.scene
            start = scn.ngeom
            mujoco.mjv_addGeoms(m, g, self.option, mujoco.MjvPerturb(), int(mujoco.mjtCatBit.mjCAT_DYNAMIC), scn)
            for k in range(start, scn.ngeom):
                geom = scn.geoms[k]
                geom.rgba[:] = GHOST_RGBA
                geom.size[:] = np.asarray(geom.size) * 1.03  # a shell around the arm, not a z-fighting twin
        rgb = self.renderer.render()
        if self._background_seen is False:
            # the camera is fixed and the floor static: moving bodies can hide empty sky, never reveal it
            return rgb
        self.renderer.enable_segmentation_rendering()
        try:
            seg = self.renderer.render()
        finally:
            self.renderer.disable_segmentation_rendering()
        empty = seg[:, :, 0] < 0
        if self._background_seen is None:
            self._background_seen = bool(empty.any())
        if empty.any():
            rgb = rgb.copy()
            rgb[empty] = self._background[empty]
        return rgb

    def _draw_path(self) -> None:
        """The desired flange path as a chain of thin capsules (decoration: not background when segmenting)."""
        import mujoco

        scn = self.renderer.scene
        pts = self.path
        assert pts is not None
        rgba = np.array(PATH_RGBA, dtype=np.float32)
        for a, b in zip(pts[:-1], pts[1:]):
            if scn.ngeom >= scn.maxgeom:
                return
            if float(np.linalg.norm(b - a)) < 1e-9:
                continue
            geom = scn.geoms[scn.ngeom]
            mujoco.mjv_initGeom(geom, int(mujoco.mjtGeom.mjGEOM_CAPSULE), np.zeros(3), np.zeros(3),
                                np.eye(3).reshape(-1), rgba)
            mujoco.mjv_connector(geom, int(mujoco.mjtGeom.mjGEOM_CAPSULE), PATH_WIDTH, a, b)
            geom.objtype = int(mujoco.mjtObj.mjOBJ_UNKNOWN)
            geom.category = int(mujoco.mjtCatBit.mjCAT_DECOR)
            geom.segid = scn.ngeom
            geom.objid = 0
            scn.ngeom += 1

    def _draw_drag(self, prop: Prop) -> None:
        """A box on the floor trailing the flange against its horizontal velocity, and the rope between them."""
        import mujoco

        m, d, scn = self.model, self.data, self.renderer.scene
        if scn.ngeom + 2 > scn.maxgeom:
            return
        flange = d.site_xpos[self._flange].copy()
        center, half, self._trail = _drag_box(m, d, self._flange, prop, self._trail)
        box = scn.geoms[scn.ngeom]
        mujoco.mjv_initGeom(box, int(mujoco.mjtGeom.mjGEOM_BOX), np.full(3, half), center, np.eye(3).reshape(-1),
                            np.array(DRAG_RGBA, dtype=np.float32))
        scn.ngeom += 1
        rope = scn.geoms[scn.ngeom]
        mujoco.mjv_initGeom(rope, int(mujoco.mjtGeom.mjGEOM_CAPSULE), np.zeros(3), np.zeros(3), np.eye(3).reshape(-1),
                            np.array(ROPE_RGBA, dtype=np.float32))
        mujoco.mjv_connector(rope, int(mujoco.mjtGeom.mjGEOM_CAPSULE), 0.006, flange, center + np.array([0, 0, half]))
        scn.ngeom += 1
        for k in (scn.ngeom - 2, scn.ngeom - 1):  # decoration, but not background in the segmentation pass
            scn.geoms[k].objtype = int(mujoco.mjtObj.mjOBJ_UNKNOWN)
            scn.geoms[k].category = int(mujoco.mjtCatBit.mjCAT_DECOR)
            scn.geoms[k].segid = k
            scn.geoms[k].objid = 0

    def close(self) -> None:
        self.renderer.close()


def _gradient(height: int, width: int) -> np.ndarray:
    w = np.linspace(0.0, 1.0, height)[:, None]
    col = BACKGROUND_TOP[None, :] * (1 - w) + BACKGROUND_BOTTOM[None, :] * w
    return np.broadcast_to(col[:, None, :], (height, width, 3)).astype(np.uint8)


def _font(size: int) -> Any:
    from pathlib import Path as _P

    import matplotlib
    from PIL import ImageFont

    path = _P(matplotlib.get_data_path()) / "fonts" / "ttf" / "DejaVuSans.ttf"
    try:
        return ImageFont.truetype(str(path), size)
    except OSError:  # pragma: no cover - matplotlib always ships DejaVu
        return ImageFont.load_default()


def annotate(image: np.ndarray, lines: Sequence[str]) -> np.ndarray:
    """Write a few lines of text in the top-left corner (for video frames)."""
    from PIL import Image, ImageDraw

    pil = Image.fromarray(image).convert("RGBA")
    layer = Image.new("RGBA", pil.size, (0, 0, 0, 0))
    draw = ImageDraw.Draw(layer)
    size = max(12, image.shape[0] // 28)
    font = _font(size)
    x = y = size // 2
    for line in lines:
        box = draw.textbbox((x, y), line, font=font)
        draw.rectangle((box[0] - 4, box[1] - 3, box[2] + 4, box[3] + 3), fill=(255, 255, 255, 170))
        draw.text((x, y), line, fill=(20, 20, 20, 255), font=font)
        y += int(size * 1.45)
    return np.asarray(Image.alpha_composite(pil, layer).convert("RGB"))


def _path_points(path: np.ndarray) -> np.ndarray:
    """At most PATH_SEGMENTS + 1 points of the logged path, evenly spaced in time, the last one kept."""
    pts = np.asarray(path, dtype=np.float64)
    pts = pts[np.isfinite(pts).all(axis=1)]
    if len(pts) <= PATH_SEGMENTS + 1:
        return pts
    idx = np.unique(np.linspace(0, len(pts) - 1, PATH_SEGMENTS + 1).round().astype(int))
    return pts[idx]


def desired_path(log: "RunLog") -> np.ndarray:
    """The log's desired flange path (task/flange_pos_d), or a one-line error for a log without it."""
    if "task/flange_pos_d" not in log.data:
        raise TvblfError(f"{log.path}: --path: the log has no task/flange_pos_d (written before tvblf logged the "
                         "flange's pose); run the scenario again")
    return np.asarray(log["task/flange_pos_d"])


def _active(windows: Sequence[Any], t: float) -> tuple[str, ...]:
    """Labels of the windows [start, end) active at t."""
    return tuple(dict.fromkeys(w.label for w in windows if w.start <= t < w.end))


def render_frames(log: "RunLog", times: Sequence[float], width: int = DEFAULT_SIZE[0], height: int = DEFAULT_SIZE[1],
                  camera: str = AUTO_CAMERA, ghost: bool = False, path: bool = False) -> list[Frame]:
    """Images of the arm at the logged states nearest ``times`` (one camera for all, so frames compare)."""
    from tvblf_cli.figures import disturbance_windows

    rows = nearest_rows(log.time, times, str(log.path))
    model = model_from_log(log)
    q, qd, dq = logged_positions(log, model), log["reference/q"], log.data.get("state/dq")
    props = scene_props(log.attrs)
    cam = _camera(model, camera, [q[k] for k in rows], width / height, [float(log.time[k]) for k in rows], props,
                  None if dq is None else [dq[k] for k in rows])
    scene = Scene(model, width, height, cam, ghost=ghost, props=props, path=desired_path(log) if path else None)
    windows = disturbance_windows(log.attrs)
    try:
        frames = []
        for k, requested in zip(rows, times):
            t = float(log.time[k])
            image = scene.render(q[k], qd[k], None if dq is None else dq[k], t)
            frames.append(Frame(t, float(requested), image, _active(windows, t)))
    finally:
        scene.close()
    return frames


def _camera(model: "mujoco.MjModel", camera: str, qs: Sequence[np.ndarray], aspect: float,
            times: Sequence[float] | None = None, props: Sequence[Prop] = (),
            dqs: Sequence[np.ndarray] | None = None) -> Any:
    import mujoco

    if camera == AUTO_CAMERA:
        return frame_camera(model, qs, aspect=aspect, times=times, props=props, dqs=dqs)
    cam_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
    if cam_id < 0:
        names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_CAMERA, i) for i in range(model.ncam)]
        raise TvblfError(f"--camera: no camera {camera!r} in the model; allowed: {', '.join([AUTO_CAMERA, *names])}")
    return cam_id


def strip_figure(frames: Sequence[Frame], title: str | None, size: str = "double") -> Any:
    """The frames side by side (up to 4 a row) with their times: a figure like the article's Figs. 3 and 6.

    Axes are placed by hand (no layout engine) so that the figure is exactly the column width and no taller than
    the images and their captions need.
    """
    import matplotlib
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from tvblf_cli.figures import SIZES, STYLE_RC

    per_row = min(len(frames), 4 if size == "double" else 2)
    rows = math.ceil(len(frames) / per_row)
    width = SIZES[size]
    h, w = frames[0].image.shape[:2]
    gap, caption, head = 0.04, 0.2, (0.24 if title else 0.04)
    panel_w = (width - gap * (per_row + 1)) / per_row
    panel_h = panel_w * h / w
    height = head + rows * (caption + panel_h) + gap
    with matplotlib.rc_context(STYLE_RC):
        fig = Figure(figsize=(width, height))
        FigureCanvasAgg(fig)
        for i, frame in enumerate(frames):
            r, c = divmod(i, per_row)
            left = gap + c * (panel_w + gap)
            top = height - head - r * (caption + panel_h) - caption
            ax = fig.add_axes((left / width, (top - panel_h) / height, panel_w / width, panel_h / height))
            ax.set_axis_off()
            ax.imshow(frame.image, interpolation="lanczos")
            text = f"t = {frame.time:.3g} s"
            if frame.active:
                text += "  (" + ", ".join(frame.active) + ")"
            ax.set_title(text, fontsize=7.5, pad=3)
        if title:
            fig.suptitle(title, y=1 - 0.06 / height, va="top")
    fig._tvblf_rc = dict(STYLE_RC)  # type: ignore[attr-defined]
    return fig


def check_video(path: Path, width: int, height: int) -> None:
    """Refuse a video request that cannot succeed, before anything is rendered."""
    if path.suffix.lower() != ".mp4":  # the user's input first, then what the machine lacks
        raise TvblfError(f"--video: {path}: the file must end in .mp4")
    try:
        import imageio.v2  # noqa: F401
        import imageio_ffmpeg  # noqa: F401  (the ffmpeg binary)
    except ImportError:
        raise TvblfError("--video needs imageio and imageio-ffmpeg: pip install 'tvblf-cli[video]'") from None
    if width % 16 or height % 16:
        raise TvblfError(f"--video-size: {width}x{height}: width and height must be multiples of 16 (H.264 blocks)")


def write_video(log: "RunLog", path: Path, fps: float = 30.0, speed: float = 1.0,
                width: int = 640, height: int = 480, camera: str = AUTO_CAMERA, ghost: bool = False,
                start: float | None = None, end: float | None = None, path_line: bool = False) -> Path:
    """An MP4 of the run (H.264 through imageio-ffmpeg), ``speed`` times real time, with the time written on it."""
    check_video(path, width, height)
    import imageio.v2 as imageio

    from tvblf_cli.figures import disturbance_windows

    t = log.time
    t0 = float(t[0]) if start is None else start
    t1 = float(t[-1]) if end is None else end
    count = max(1, int(math.floor((t1 - t0) / speed * fps)) + 1)
    times = [t0 + i * speed / fps for i in range(count)]
    times = [min(x, float(t[-1])) for x in times]
    rows = nearest_rows(t, times, str(log.path))
    model = model_from_log(log)
    q, qd, dq = logged_positions(log, model), log["reference/q"], log.data.get("state/dq")
    props = scene_props(log.attrs)
    sample = rows[:: max(1, len(rows) // 200)]
    cam = _camera(model, camera, [q[k] for k in sample], width / height, [float(t[k]) for k in sample], props,
                  None if dq is None else [dq[k] for k in sample])
    scene = Scene(model, width, height, cam, ghost=ghost, quality="video", props=props,
                  path=desired_path(log) if path_line else None)
    windows = disturbance_windows(log.attrs)
    tag = "" if log.status in ("", "completed") else f" [{log.status.upper()}]"
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        with atomic_target(path, "write the video", suffix=".mp4") as tmp:  # ffmpeg picks the format by extension
            writer = imageio.get_writer(str(tmp), fps=fps, codec="libx264", quality=7, macro_block_size=16,
                                        ffmpeg_log_level="error")
            try:
                for k in rows:
                    tk = float(t[k])
                    lines = [f"{log.name}{tag}   t = {tk:.2f} s"]
                    active = _active(windows, tk)
                    if active:
                        lines.append(", ".join(active) + " active")
                    image = scene.render(q[k], qd[k], None if dq is None else dq[k], tk)
                    writer.append_data(annotate(image, lines))
            finally:
                writer.close()
    finally:
        scene.close()
    return path


def save_png(image: np.ndarray, path: Path) -> Path:
    """Write an RGB image atomically."""
    from PIL import Image

    with atomic_target(path, "write image") as tmp:
        Image.fromarray(image).save(tmp, format="PNG")
    return path
