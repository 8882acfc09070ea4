"""The flange in Pinocchio: the same tool point as the plant's ``flange`` site, as a frame of Pinocchio's model.

The plant carries a site named ``flange`` (the file's, or the one tvblf adds at the origin of the last link:
:mod:`tvblf_cli.robots.model`). Pinocchio reads the file on its own and names bodies (MJCF bodies, URDF links) as
MuJoCo does, so the flange frame is the site's placement in its body, read from the compiled plant, attached to
Pinocchio's frame of that body. Inverse kinematics (tasks/ik.py) and the tests of kit's kinematics use it.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from tvblf_cli.robots.arm import FLANGE_SITE

PIN_FLANGE = "tvblf_flange"
"""The name of the frame :func:`add_flange_frame` adds (distinct from a file's own 'flange' site frame)."""


def site_placement(mj_model: Any) -> tuple[str, np.ndarray, np.ndarray]:
    """(body name, position (3,), rotation (3, 3)) of the flange site in its body's frame, in a MuJoCo model."""
    import mujoco

    sid = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_SITE, FLANGE_SITE)
    if sid < 0:
        raise ValueError(f"the model has no site {FLANGE_SITE!r}")
    body = mujoco.mj_id2name(mj_model, mujoco.mjtObj.mjOBJ_BODY, int(mj_model.site_bodyid[sid]))
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, np.asarray(mj_model.site_quat[sid], dtype=np.float64))
    return body, np.array(mj_model.site_pos[sid], dtype=np.float64), rot.reshape(3, 3)


def add_flange_frame(pin_model: Any, mj_model: Any) -> int:
    """Add the flange frame to Pinocchio's model (once; the data must be created after) and return its id."""
    import pinocchio as pin

    if pin_model.existFrame(PIN_FLANGE):
        return int(pin_model.getFrameId(PIN_FLANGE))
    body, pos, rot = site_placement(mj_model)
    if not pin_model.existFrame(body):
        raise ValueError(f"Pinocchio's model has no frame for body {body!r}")
    parent = pin_model.frames[pin_model.getFrameId(body)]
    placement = parent.placement * pin.SE3(rot, pos)
    frame = pin.Frame(PIN_FLANGE, parent.parentJoint, pin_model.getFrameId(body), placement, pin.FrameType.OP_FRAME)
    return int(pin_model.addFrame(frame))
