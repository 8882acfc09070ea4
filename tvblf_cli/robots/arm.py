"""Read an arm from an MJCF or URDF file: which joints tvblf drives, and what the file says about them.

An arm is a file. The built-in arms (``iiwa14``, ``planar2``, ``panda``) are files in ``robots/arms/`` read by the
same code as a user's. :func:`read_arm` reads the file once with MuJoCo and returns an :class:`Arm`: the joints
tvblf drives (the file's 1-DoF joints, hinge/revolute and slide/prismatic, in model order, or the subset
``robot.joints`` names), and the file's own ranges, torque limits, armature and damping for them. It refuses, with
one line naming the file and the reason, what tvblf cannot drive: free and ball joints, equality constraints
between driven joints, joints with a non-zero ``ref``, a file without a movable joint.

What tvblf changes when it builds the plant from the file (:mod:`tvblf_cli.robots.build`): every actuator of the
file is replaced by one torque motor per driven joint (gear 1, unlimited; a position or velocity servo's gains are
dropped, its force range kept as a torque limit), joints the scenario does not drive are locked at q = 0, sensors
and keyframes are dropped, and the scenario's time step, integrator, armature, damping and collisions are applied.
"""

from __future__ import annotations

import difflib
import hashlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from tvblf_cli.engine.messages import MujocoWarnings
from tvblf_cli.errors import ScenarioError

ARMS_DIR = Path(__file__).with_name("arms")
"""The built-in arm files; a built-in's name is its file's stem."""
MAX_ARM_BYTES = 20_000_000
"""An arm file (MJCF or URDF text) larger than this is refused before parsing."""
FLANGE_SITE = "flange"
"""The tool point: a site of this name in the file, else tvblf adds one at the origin of the last driven link."""


def builtin_arms() -> dict[str, Path]:
    """Name -> file of every built-in arm."""
    return {p.stem: p for p in sorted(ARMS_DIR.glob("*.xml"))}


@dataclass(frozen=True)
class Arm:
    """What tvblf read from an arm file (numpy arrays are per driven joint, in model order)."""

    ref: str
    """robot.model as written: a built-in name or a path."""
    path: Path
    builtin: str | None
    fmt: str
    """'mjcf' or 'urdf'."""
    text: str
    sha256: str
    joints: tuple[str, ...]
    joint_types: tuple[str, ...]
    """'hinge' or 'slide' per driven joint."""
    locked: tuple[str, ...]
    """The file's 1-DoF joints that robot.joints leaves out: held at q = 0 in the plant."""
    bodies: tuple[str, ...]
    """The body each driven joint moves (its child link)."""
    links: tuple[tuple[str, ...], ...]
    """Per driven joint, the bodies that move rigidly with its body (the body itself first, then the fixed and
    locked bodies hanging from it): what ``model_error.mass_scale`` scales per joint."""
    body_names: tuple[str, ...]
    """Every named body of the plant except the world (what a disturbance's ``body`` may name)."""
    ranges: np.ndarray
    """(n, 2) joint ranges (rad or m); -inf/+inf where the file gives none."""
    range_enforced: np.ndarray
    """True where MuJoCo enforces the range as a joint limit (the file's ``limited``; URDF limits are)."""
    torque_limits: np.ndarray
    """(n,) the file's own torque limit (N m or N); +inf where the file gives none."""
    limit_sources: tuple[str, ...]
    armature: np.ndarray
    damping: np.ndarray
    total_mass: float
    moving_mass: float
    flange_body: str
    flange_is_file_site: bool
    notes: tuple[str, ...] = field(default_factory=tuple)

    @property
    def n(self) -> int:
        return len(self.joints)

    @property
    def last_link(self) -> str:
        return self.bodies[-1]

    @property
    def label(self) -> str:
        """How messages name the arm: the built-in's name, else its path (relative to the working folder when the
        file is inside it)."""
        if self.builtin is not None:
            return self.builtin
        try:
            return str(self.path.resolve().relative_to(Path.cwd().resolve()))
        except (OSError, ValueError):
            return str(self.path)

    def joints_phrase(self) -> str:
        """'arms/my_arm.xml has 3 joints (yaw, shoulder, elbow)'."""
        word = "joint" if self.n == 1 else "joints"
        return f"{self.label} has {self.n} {word} ({', '.join(self.joints)})"


# ----------------------------------------------------------------------------------------------------------------
# Finding and reading the file


def resolve(ref: str, base_dir: Path | None, field_path: str = "robot.model") -> tuple[Path, str | None]:
    """The file a ``robot.model`` value names: a built-in, or a path relative to ``base_dir`` (the scenario's
    folder; the working folder when None)."""
    builtins = builtin_arms()
    if ref in builtins:
        return builtins[ref], ref
    path = Path(ref).expanduser()
    if not path.is_absolute():
        path = (base_dir or Path.cwd()) / path
    where = f"{field_path}: " if field_path else ""
    if path.suffix.lower() == ".xacro":
        raise ScenarioError(f"{where}{ref!r}: {_XACRO_TEXT}")
    if path.suffix.lower() not in (".xml", ".urdf", ".mjcf"):
        close = difflib.get_close_matches(ref, list(builtins), n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise ScenarioError(f"{where}{ref!r} is neither a built-in arm ({', '.join(builtins)}) nor an MJCF "
                            f"(.xml) or URDF (.urdf) file{hint}")
    return path, None


_XACRO_TEXT = ("a xacro file (ROS macros: xacro:property, xacro:macro, ${...}); tvblf reads plain URDF or MJCF: "
               "expand it first (e.g. `xacro arm.urdf.xacro > arm.urdf`) and give tvblf the .urdf")


def _at(field_path: str, path: Path) -> str:
    """The start of a message about the file: 'robot.model: FILE: ' (or 'FILE: ' without a field)."""
    return f"{field_path}: {path}: " if field_path else f"{path}: "


def _read_text(path: Path, field_path: str) -> tuple[str, bytes]:
    try:
        if not path.exists():
            raise ScenarioError(f"{_at(field_path, path)}no such file")
        if not path.is_file():
            raise ScenarioError(f"{_at(field_path, path)}not a regular file, expected an MJCF or URDF file")
        size = path.stat().st_size
        if size > MAX_ARM_BYTES:
            raise ScenarioError(f"{_at(field_path, path)}file is {size} bytes; arm files are limited to "
                                f"{MAX_ARM_BYTES} bytes")
        raw = path.read_bytes()
    except OSError as exc:
        raise ScenarioError(f"{_at(field_path, path)}cannot read ({exc.strerror or exc})") from None
    try:
        return raw.decode("utf-8"), raw
    except UnicodeDecodeError as exc:
        raise ScenarioError(f"{_at(field_path, path)}not UTF-8 text (byte {exc.start}): expected an MJCF or URDF "
                            "file") from None


def file_format(path: Path, text: str) -> str:
    """'urdf' for a file whose root element is <robot>, else 'mjcf' (MuJoCo decides the same way)."""
    head = text.lstrip()
    while head.startswith("<?") or head.startswith("<!--"):
        end = head.find("?>") + 2 if head.startswith("<?") else head.find("-->") + 3
        if end < 3:
            break
        head = head[end:].lstrip()
    return "urdf" if head.startswith("<robot") else "mjcf"


def one_line(exc: BaseException) -> str:
    """A library's error message as one line (MuJoCo's span several, with the element's position last)."""
    lines = [line.strip() for line in str(exc).splitlines() if line.strip()]
    return "; ".join(lines) if lines else type(exc).__name__


def _warned(messages: list[str]) -> str:
    """MuJoCo's warnings while it read the file (e.g. "XML contains a 'NaN'"), as a clause of tvblf's line."""
    return f" (MuJoCo warned: {'; '.join(messages)})" if messages else ""


def load_spec(path: Path, fmt: str, field_path: str = "robot.model", warned: list[str] | None = None) -> Any:
    """The file as a MuJoCo spec. URDF: fixed links stay bodies (``fusestatic`` off), so every link keeps its name
    for disturbances and the flange; MuJoCo's other URDF defaults (visual geoms discarded) are kept.

    MuJoCo's warnings while parsing go into the error's line, or into ``warned`` when the file parses (the first
    read, :func:`read_arm`, keeps them as notes; a later parse of the same file repeats nothing)."""
    import mujoco

    with MujocoWarnings() as mj:
        try:
            spec = mujoco.MjSpec.from_file(str(path))
        except Exception as exc:  # mujoco raises ValueError for parse errors
            raise ScenarioError(f"{_at(field_path, path)}MuJoCo cannot read it: {one_line(exc)}"
                                f"{_warned(mj.messages)}") from None
    if warned is not None:
        warned.extend(mj.messages)
    if fmt == "urdf":
        spec.compiler.fusestatic = False
    if spec.compiler.discardvisual:
        _discard_visual(spec)
    return spec


def _discard_visual(spec: Any) -> None:
    """Drop the geoms MuJoCo's ``discardvisual`` would (those that collide with nothing), and the meshes only they
    used, now; then turn the option off. Done at compile time, the option would also discard the geoms tvblf makes
    non-colliding (robot.collisions: false), leaving a URDF arm nothing to render."""
    import mujoco

    for geom in [g for g in spec.geoms if g.contype == 0 and g.conaffinity == 0]:
        spec.delete(geom)
    used = {g.meshname for g in spec.geoms if g.type == mujoco.mjtGeom.mjGEOM_MESH}
    for mesh in [m for m in spec.meshes if m.name not in used]:
        spec.delete(mesh)
    spec.compiler.discardvisual = False


def compile_spec(spec: Any, path: Path, field_path: str = "robot.model", warned: list[str] | None = None) -> Any:
    """The compiled model; MuJoCo's warnings as in :func:`load_spec`."""
    with MujocoWarnings() as mj:
        try:
            model = spec.compile()
        except Exception as exc:  # a missing mesh, a bad inertia ...: MuJoCo's compiler says which
            raise ScenarioError(f"{_at(field_path, path)}MuJoCo cannot compile it: {one_line(exc)}"
                                f"{_warned((warned or []) + mj.messages)}") from None
    if warned is not None:
        warned.extend(mj.messages)
    return model


# ----------------------------------------------------------------------------------------------------------------
# What the file says


_JOINT_TYPES = {2: "slide", 3: "hinge"}  # mjtJoint: 0 free, 1 ball, 2 slide, 3 hinge


def _name(model: Any, obj: Any, i: int) -> str:
    import mujoco

    return mujoco.mj_id2name(model, obj, i) or ""


def _select_joints(model: Any, path: Path, wanted: tuple[str, ...] | None, field_path: str,
                   joints_field: str) -> tuple[list[int], list[int]]:
    """(driven joint ids, locked joint ids), both in model order."""
    import mujoco

    one_dof: list[int] = []
    for j in range(model.njnt):
        jtype = int(model.jnt_type[j])
        name = _name(model, mujoco.mjtObj.mjOBJ_JOINT, j)
        body = _name(model, mujoco.mjtObj.mjOBJ_BODY, int(model.jnt_bodyid[j])) or f"#{model.jnt_bodyid[j]}"
        if jtype in (0, 1):
            kind = "free" if jtype == 0 else "ball"
            raise ScenarioError(
                f"{_at(field_path, path)}joint {name or '#' + str(j)!r} (body {body!r}) is a {kind} joint; tvblf "
                "drives fixed-base arms of hinge (revolute) and slide (prismatic) joints only")
        if not name:
            raise ScenarioError(f"{_at(field_path, path)}joint #{j} of body {body!r} has no name; tvblf names joints "
                                "in scenarios and logs: give it one")
        if model.qpos0[model.jnt_qposadr[j]] != 0.0:
            raise ScenarioError(
                f"{_at(field_path, path)}joint {name!r} has ref = {model.qpos0[model.jnt_qposadr[j]]:g}; tvblf needs "
                "ref = 0 (q = 0 is the pose written in the file)")
        one_dof.append(j)
    if not one_dof:
        raise ScenarioError(f"{_at(field_path, path)}no movable joint (hinge/revolute or slide/prismatic); an arm "
                            "needs at least one")
    names = [_name(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in one_dof]
    if wanted is None:
        return one_dof, []
    if len(wanted) == 0:
        raise ScenarioError(f"{joints_field}: an empty list; name at least one of {', '.join(names)}")
    seen: set[str] = set()
    for w in wanted:
        if w not in names:
            close = difflib.get_close_matches(w, names, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise ScenarioError(f"{joints_field}: {path} has no movable joint {w!r} (it has {', '.join(names)}){hint}")
        if w in seen:
            raise ScenarioError(f"{joints_field}: {w!r} is listed twice")
        seen.add(w)
    order = [n for n in names if n in seen]
    if list(wanted) != order:
        raise ScenarioError(
            f"{joints_field}: list the joints in the file's order ({', '.join(order)}): the plant's state, every "
            "per-joint value and the log's columns share that order")
    driven = [j for j, n in zip(one_dof, names) if n in seen]
    locked = [j for j, n in zip(one_dof, names) if n not in seen]
    return driven, locked


def _moved_by(model: Any, body: int, dofs: set[int]) -> bool:
    """True when one of ``dofs`` moves ``body`` (a dof of the body or of an ancestor)."""
    b = body
    while b > 0:
        for d in range(model.body_dofadr[b], model.body_dofadr[b] + model.body_dofnum[b]):
            if d in dofs:
                return True
        b = int(model.body_parentid[b])
    return False


def _torque_limits(model: Any, driven: list[int], names: list[str]) -> tuple[np.ndarray, list[str], list[str]]:
    """The file's torque limit per driven joint: the tightest of the joint's actuatorfrcrange (URDF effort), and
    each joint actuator's forcerange x |gear| and, for a plain motor, ctrlrange x |gear x gain|."""
    import mujoco

    n = len(driven)
    limit = np.full(n, np.inf)
    sources: list[list[str]] = [[] for _ in range(n)]
    notes: list[str] = []
    col = {j: i for i, j in enumerate(driven)}

    def take(i: int, lo: float, hi: float, what: str) -> None:
        value = min(-lo, hi)
        if value <= 0:
            return
        if lo != -hi:
            notes.append(f"{names[i]}: {what} [{lo:g}, {hi:g}] is asymmetric; tvblf clips to +-{value:g}")
        if value < limit[i]:
            limit[i] = value
        sources[i].append(what)

    for j, i in col.items():
        if model.jnt_actfrclimited[j]:
            lo, hi = model.jnt_actfrcrange[j]
            take(i, float(lo), float(hi), "actuatorfrcrange")
    for a in range(model.nu):
        if int(model.actuator_trntype[a]) != int(mujoco.mjtTrn.mjTRN_JOINT):
            continue
        j = int(model.actuator_trnid[a, 0])
        if j not in col:
            continue
        i = col[j]
        gear = abs(float(model.actuator_gear[a, 0]))
        aname = _name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, a) or f"#{a}"
        if model.actuator_forcelimited[a]:
            lo, hi = model.actuator_forcerange[a]
            take(i, float(lo) * gear, float(hi) * gear, f"actuator {aname!r} forcerange x gear")
        plain_motor = (int(model.actuator_gaintype[a]) == 0 and int(model.actuator_biastype[a]) == 0
                       and int(model.actuator_dyntype[a]) == 0)
        if plain_motor and model.actuator_ctrllimited[a]:
            g = gear * abs(float(model.actuator_gainprm[a, 0]))
            lo, hi = model.actuator_ctrlrange[a]
            take(i, float(lo) * g, float(hi) * g, f"actuator {aname!r} ctrlrange x gear")
    return limit, [" and ".join(s) if s else "none in the file" for s in sources], notes


def _actuator_notes(model: Any, driven: list[int]) -> list[str]:
    """Which of the file's actuators tvblf replaces by torque motors, and why it says so."""
    import mujoco

    kinds = []
    for a in range(model.nu):
        aname = _name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, a) or f"#{a}"
        trn = int(model.actuator_trntype[a])
        gaintype, biastype = int(model.actuator_gaintype[a]), int(model.actuator_biastype[a])
        if trn != int(mujoco.mjtTrn.mjTRN_JOINT) or int(model.actuator_trnid[a, 0]) not in driven:
            kinds.append(f"{aname!r} (not on a driven joint: removed)")
        elif gaintype == 0 and biastype == 0 and int(model.actuator_dyntype[a]) == 0:
            continue  # a torque motor: its gear and limits are read; tvblf's motor takes its place
        elif biastype == 1:
            kinds.append(f"{aname!r} (a servo: replaced by a torque motor, its gains dropped)")
        else:
            kinds.append(f"{aname!r} (not a plain torque motor: replaced by one)")
    if not kinds:
        return []
    return ["actuators " + ", ".join(kinds)]


def _check_equalities(model: Any, path: Path, driven: list[int], field_path: str,
                      mimic: dict[str, str] | None = None) -> list[str]:
    """Equality constraints that touch a driven joint are refused; others (e.g. between locked fingers) dropped.
    A URDF's ``<mimic>`` joints are MuJoCo equality constraints: named as the file has them."""
    import mujoco

    notes = []
    dofs = {int(model.jnt_dofadr[j]) for j in driven}
    mimic = mimic or {}
    for e in range(model.neq):
        etype = int(model.eq_type[e])
        ename = _name(model, mujoco.mjtObj.mjOBJ_EQUALITY, e) or f"#{e}"
        if etype == int(mujoco.mjtEq.mjEQ_JOINT):
            pair = {_name(model, mujoco.mjtObj.mjOBJ_JOINT, int(model.eq_obj1id[e])),
                    _name(model, mujoco.mjtObj.mjOBJ_JOINT, int(model.eq_obj2id[e]))}
            follower = next((j for j, lead in mimic.items() if {j, lead} == pair), None)
            if follower is not None:
                what = f"joint {follower!r} mimics {mimic[follower]!r} (a URDF <mimic>)"
                if any(int(model.eq_obj1id[e]) == j or int(model.eq_obj2id[e]) == j for j in driven):
                    raise ScenarioError(
                        f"{_at(field_path, path)}{what}; tvblf drives every joint independently: remove the "
                        f"<mimic> element, or leave both joints out of robot.joints (locked at q = 0)")
                notes.append(f"{what}: both locked, the mimic dropped")
                continue
        touches = False
        if etype == int(mujoco.mjtEq.mjEQ_JOINT):
            touches = any(int(model.eq_obj1id[e]) == j or int(model.eq_obj2id[e]) == j for j in driven)
        elif etype in (int(mujoco.mjtEq.mjEQ_CONNECT), int(mujoco.mjtEq.mjEQ_WELD)):
            objtype = int(model.eq_objtype[e]) if hasattr(model, "eq_objtype") else int(mujoco.mjtObj.mjOBJ_BODY)
            if objtype == int(mujoco.mjtObj.mjOBJ_BODY):
                touches = any(_moved_by(model, int(b), dofs) for b in (model.eq_obj1id[e], model.eq_obj2id[e]))
            else:
                touches = True
        else:
            touches = True
        if touches:
            raise ScenarioError(
                f"{_at(field_path, path)}equality constraint {ename!r} acts on driven joints; tvblf drives independent "
                "joints (lock its joints by leaving them out of robot.joints, or remove the constraint)")
        notes.append(f"equality constraint {ename!r} between locked joints dropped")
    return notes


def _tool_body(model: Any, body: int) -> str:
    """The last driven link, or the end of the chain of fixed links hanging from it alone (a URDF's tool0 or
    ee_link): the body whose origin is the flange when the file has no flange site."""
    import mujoco

    while True:
        children = [b for b in range(body + 1, model.nbody) if int(model.body_parentid[b]) == body]
        if len(children) != 1 or model.body_jntnum[children[0]] != 0:
            break
        if not _name(model, mujoco.mjtObj.mjOBJ_BODY, children[0]):
            break
        body = children[0]
    return _name(model, mujoco.mjtObj.mjOBJ_BODY, body)


_CACHE: dict[tuple[Any, ...], Arm] = {}


def read_arm(ref: str, joints: tuple[str, ...] | list[str] | None = None, base_dir: Path | None = None,
             field_path: str = "robot.model", joints_field: str = "robot.joints") -> Arm:
    """Read and check the arm ``ref`` names (cached per file content and joint choice)."""
    path, builtin = resolve(ref, base_dir, field_path)
    text, raw = _read_text(path, field_path)
    sha = hashlib.sha256(raw).hexdigest()
    wanted = tuple(joints) if joints is not None else None
    key = (str(path.resolve()), sha, wanted, ref)
    if key in _CACHE:
        return _CACHE[key]
    fmt = file_format(path, text)
    mimic = _check_text(path, text, fmt, field_path)
    warned: list[str] = []
    spec = load_spec(path, fmt, field_path, warned)
    model = compile_spec(spec, path, field_path, warned)
    arm = _describe(model, ref, path, builtin, fmt, text, sha, wanted, field_path, joints_field, mimic,
                    [f"MuJoCo warned: {w}" for w in warned])
    _CACHE[key] = arm
    return arm


def _check_text(path: Path, text: str, fmt: str, field_path: str) -> dict[str, str]:
    """What MuJoCo's reading would misreport, checked on the text: a xacro file (MuJoCo reads its macros as
    unknown elements and reports a missing parent or child), and in a URDF a joint name given twice (MuJoCo
    reports the second as having no name). Returns the URDF's mimic joints, {joint: the joint it follows}."""
    if "xmlns:xacro" in text or "<xacro:" in text:
        raise ScenarioError(f"{_at(field_path, path)}{_XACRO_TEXT}")
    if fmt != "urdf":
        return {}
    import xml.etree.ElementTree as ET

    try:
        root = ET.fromstring(text)
    except ET.ParseError:
        return {}  # MuJoCo's parser says where
    seen: dict[str, str] = {}
    mimic: dict[str, str] = {}
    for joint in root.findall("joint"):  # the robot's own joints (a <transmission> names joints too)
        name = joint.get("name", "")
        child = joint.find("child")
        link = child.get("link", "?") if child is not None else "?"
        if name and name in seen:
            raise ScenarioError(f"{_at(field_path, path)}joint name {name!r} is used twice (the joints to links "
                                f"{seen[name]!r} and {link!r}); every joint needs a name of its own")
        seen[name] = link
        follows = joint.find("mimic")
        if follows is not None and follows.get("joint"):
            mimic[name] = str(follows.get("joint"))
    return mimic


def _describe(model: Any, ref: str, path: Path, builtin: str | None, fmt: str, text: str, sha: str,
              wanted: tuple[str, ...] | None, field_path: str, joints_field: str,
              mimic: dict[str, str] | None = None, warned: list[str] | None = None) -> Arm:
    import mujoco

    driven, locked = _select_joints(model, path, wanted, field_path, joints_field)
    names = [_name(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in driven]
    notes = list(warned or []) + _check_equalities(model, path, driven, field_path, mimic or {})
    dofs = [int(model.jnt_dofadr[j]) for j in driven]
    ranges = np.empty((len(driven), 2))
    for i, j in enumerate(driven):
        lo, hi = (float(v) for v in model.jnt_range[j])
        ranges[i] = (lo, hi) if hi > lo else (-np.inf, np.inf)
    enforced = np.array([bool(model.jnt_limited[j]) for j in driven])
    limits, sources, limit_notes = _torque_limits(model, driven, names)
    if fmt == "urdf":
        sources = [src.replace("actuatorfrcrange", "URDF effort") for src in sources]
    notes += limit_notes
    if not np.isfinite(limits).any():
        notes.append("no torque limits in the file: torque_limits: spec applies none")
    elif not np.isfinite(limits).all():
        notes.append("no torque limit in the file for " + ", ".join(n for n, l in zip(names, limits) if np.isinf(l)))
    armature = model.dof_armature[dofs].astype(np.float64)
    damping = model.dof_damping[dofs].astype(np.float64)
    # Actuator-side armature and damping (MuJoCo >= 3.3) reach the joint times gear^2; tvblf's motors have none,
    # so they are folded into the joint's values.
    col = {j: i for i, j in enumerate(driven)}
    for a in range(model.nu):
        if int(model.actuator_trntype[a]) == int(mujoco.mjtTrn.mjTRN_JOINT) and int(model.actuator_trnid[a, 0]) in col:
            g2 = float(model.actuator_gear[a, 0]) ** 2
            i = col[int(model.actuator_trnid[a, 0])]
            armature[i] += float(getattr(model, "actuator_armature", np.zeros(model.nu))[a]) * g2
            damping[i] += float(getattr(model, "actuator_damping", np.zeros(model.nu))[a]) * g2
    notes += _actuator_notes(model, driven)
    if locked:
        notes.append("locked at q = 0 (not in robot.joints): "
                     + ", ".join(_name(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in locked))
    if model.nsensor:
        notes.append(f"{model.nsensor} sensor(s) dropped (tvblf reads the state directly)")
    bodies = tuple(_name(model, mujoco.mjtObj.mjOBJ_BODY, int(model.jnt_bodyid[j])) or f"#{model.jnt_bodyid[j]}"
                   for j in driven)
    body_names = tuple(n for n in (_name(model, mujoco.mjtObj.mjOBJ_BODY, b) for b in range(1, model.nbody)) if n)
    owner = {int(model.jnt_bodyid[j]): i for i, j in enumerate(driven)}
    groups: list[list[str]] = [[] for _ in driven]
    for b in range(1, model.nbody):
        a = b
        while a > 0 and a not in owner:
            a = int(model.body_parentid[a])
        name = _name(model, mujoco.mjtObj.mjOBJ_BODY, b)
        if a > 0 and name:
            groups[owner[a]].append(name)
    dofset = set(dofs)
    moving = sum(float(model.body_mass[b]) for b in range(1, model.nbody) if _moved_by(model, b, dofset))
    sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, FLANGE_SITE)
    if sid >= 0:
        flange_body = _name(model, mujoco.mjtObj.mjOBJ_BODY, int(model.site_bodyid[sid]))
    else:
        flange_body = _tool_body(model, int(model.jnt_bodyid[driven[-1]]))
        notes.append(f"no site {FLANGE_SITE!r} in the file: the flange (drag, payload) is the origin of "
                     f"{flange_body!r}")
    return Arm(
        ref=ref, path=path, builtin=builtin, fmt=fmt, text=text, sha256=sha, joints=tuple(names),
        joint_types=tuple(_JOINT_TYPES[int(model.jnt_type[j])] for j in driven),
        locked=tuple(_name(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in locked), bodies=bodies,
        links=tuple(tuple(g) for g in groups), body_names=body_names, ranges=ranges, range_enforced=enforced, torque_limits=limits,
        limit_sources=tuple(sources), armature=armature, damping=damping,
        total_mass=float(model.body_mass[1:].sum()), moving_mass=moving, flange_body=flange_body,
        flange_is_file_site=sid >= 0, notes=tuple(notes),
    )
