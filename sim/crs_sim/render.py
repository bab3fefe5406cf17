"""Pictures of the simulated world: still frames and an animated GIF of a run.

Frames come from PyBullet's software renderer (``ER_TINY_RENDERER``), which
works without a display (DIRECT mode). The camera is aimed at the hole, the
origin of the task frame T, from a pose fixed in T: above the surface and out
on the approach side (+x of T) and to the side (-y of T), with T's z (the hole
axis) pointing up in the picture. So the pictures look the same whatever the
fixture's orientation in the world W.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np
import pybullet as p

from crs_py.errors import InputError, SimError
from crs_py.frames import matrix_to_quat

#: Default picture size, pixels (width, height).
DEFAULT_SIZE: tuple[int, int] = (320, 240)


def pose_to_pq(X: Any) -> tuple[np.ndarray, np.ndarray]:
    """Position and quaternion (xyzw) of a pose given as ``(p, q)`` or a 4x4 matrix.

    Args:
        X: Either a pair ``(p_xyz, q_xyzw)`` (as PyBullet returns poses) or a
            homogeneous 4x4 transform (NumPy array or nested sequence).

    Raises:
        SimError: ``X`` is neither.
    """
    arr = np.asarray(X, dtype=object)
    if arr.shape == (4, 4):
        m = np.asarray(X, dtype=float)
        return m[:3, 3].copy(), np.asarray(matrix_to_quat(m[:3, :3]), dtype=float)
    try:
        pos, quat = X
        pos_a = np.asarray(pos, dtype=float).reshape(3)
        quat_a = np.asarray(quat, dtype=float).reshape(4)
    except (TypeError, ValueError) as exc:
        raise SimError(f"not a pose (expected (p, q) or a 4x4 matrix): {X!r}") from exc
    return pos_a, quat_a


@dataclass(frozen=True)
class Camera:
    """A camera fixed in the task frame T, aimed at T's origin.

    Attributes:
        p_TEye_T: Eye position in T, m.
        p_TTarget_T: Point looked at, in T, m.
        fov_deg: Vertical field of view.
        near_m: Near clip distance.
        far_m: Far clip distance.
    """

    p_TEye_T: tuple[float, float, float] = (0.16, -0.22, 0.13)
    p_TTarget_T: tuple[float, float, float] = (0.0, 0.0, 0.02)
    fov_deg: float = 35.0
    near_m: float = 0.01
    far_m: float = 3.0

    def matrices(self, X_WT: Any, size: tuple[int, int]) -> tuple[list[float], list[float]]:
        """PyBullet view and projection matrices for the task frame pose ``X_WT``."""
        p_WT, q_WT = pose_to_pq(X_WT)
        R_WT = np.asarray(p.getMatrixFromQuaternion(q_WT.tolist()), dtype=float).reshape(3, 3)
        eye_W = p_WT + R_WT @ np.asarray(self.p_TEye_T)
        target_W = p_WT + R_WT @ np.asarray(self.p_TTarget_T)
        up_W = R_WT[:, 2]
        view = p.computeViewMatrix(eye_W.tolist(), target_W.tolist(), up_W.tolist())
        width, height = size
        proj = p.computeProjectionMatrixFOV(self.fov_deg, width / height,
                                            self.near_m, self.far_m)
        return list(view), list(proj)


def render_rgb(client: int, X_WT: Any, size: tuple[int, int] = DEFAULT_SIZE,
               camera: Camera | None = None) -> np.ndarray:
    """One RGB picture of the world, aimed at the hole.

    Args:
        client: PyBullet physics client id.
        X_WT: Pose of the task frame T in the world W.
        size: Picture (width, height), pixels.
        camera: Camera placement in T (the default when None).

    Returns:
        ``uint8`` array of shape (height, width, 3).

    Raises:
        InputError: a size that is not positive.
        SimError: the renderer gives no picture.
    """
    width, height = int(size[0]), int(size[1])
    if width <= 0 or height <= 0:
        raise InputError(f"picture size must be positive, got {size!r}")
    view, proj = (camera or Camera()).matrices(X_WT, (width, height))
    try:
        out = p.getCameraImage(width, height, viewMatrix=view, projectionMatrix=proj,
                               renderer=p.ER_TINY_RENDERER,
                               flags=p.ER_NO_SEGMENTATION_MASK,
                               physicsClientId=client)
    except p.error as exc:
        raise SimError(f"render failed: {exc}") from exc
    rgba = np.asarray(out[2], dtype=np.uint8).reshape(height, width, 4)
    return np.ascontiguousarray(rgba[:, :, :3])


def save_png(rgb: np.ndarray, path: str | Path) -> None:
    """Write an RGB picture as a PNG.

    Raises:
        InputError: the file cannot be written.
    """
    from PIL import Image

    try:
        Image.fromarray(rgb, mode="RGB").save(str(path), format="PNG")
    except OSError as exc:
        raise InputError(f"{path}: cannot write picture: {exc}") from None


def save_gif(frames: Sequence[np.ndarray], path: str | Path, frame_ms: int) -> None:
    """Write RGB frames as a looping animated GIF.

    Args:
        frames: At least one picture, all the same size.
        path: Output file.
        frame_ms: Display time of each frame, ms.

    Raises:
        InputError: no frames, or the file cannot be written.
    """
    from PIL import Image

    if not frames:
        raise InputError(f"{path}: no frames to write")
    images = [Image.fromarray(f, mode="RGB").quantize(colors=128, method=Image.Quantize.MEDIANCUT)
              for f in frames]
    try:
        images[0].save(str(path), format="GIF", save_all=True, append_images=images[1:],
                       duration=int(frame_ms), loop=0, optimize=False, disposal=1)
    except OSError as exc:
        raise InputError(f"{path}: cannot write animation: {exc}") from None


@dataclass
class FrameRecorder:
    """Run observer that keeps one picture every ``every`` control ticks.

    Call it as ``observer(world, tick_record)``; it needs ``world.client`` and
    ``world.X_WT``. When more than ``max_frames`` pictures pile up, it drops
    every other one and doubles ``every``, so a run of any length yields at
    most ``max_frames`` evenly spaced frames.

    Attributes:
        every: Ticks between pictures (grows as frames are dropped).
        max_frames: Most pictures kept.
        size: Picture (width, height), pixels.
        camera: Camera placement in T.
        frames: The pictures so far, oldest first.
        ticks: Ticks observed so far.
    """

    every: int = 10
    max_frames: int = 80
    size: tuple[int, int] = DEFAULT_SIZE
    camera: Camera = field(default_factory=Camera)
    frames: list[np.ndarray] = field(default_factory=list)
    ticks: int = 0

    def __post_init__(self) -> None:
        if self.every < 1:
            raise InputError(f"frame interval must be >= 1 tick, got {self.every}")
        if self.max_frames < 2:
            raise InputError(f"max_frames must be >= 2, got {self.max_frames}")

    def __call__(self, world: Any, tick: Any = None) -> None:
        """Observe one control tick; take a picture on every ``every``-th."""
        if self.ticks % self.every == 0:
            self.capture(world)
        self.ticks += 1

    def capture(self, world: Any) -> None:
        """Take a picture now (also used for the final frame)."""
        self.frames.append(render_rgb(world.client, world.X_WT, self.size, self.camera))
        if len(self.frames) > self.max_frames:
            self.frames = self.frames[::2]
            self.every *= 2

    def frame_ms(self, control_hz: float, minimum_ms: int = 40, maximum_ms: int = 200) -> int:
        """Frame display time that plays the run at about real time, clamped, ms."""
        ms = int(round(1000.0 * self.every / control_hz))
        return max(minimum_ms, min(maximum_ms, ms))


@dataclass(frozen=True)
class Snapshot:
    """The kinematic state of every body of a PyBullet client, enough to redraw it.

    Attributes:
        bodies: Per body, in client order: ``(unique id, base position in W (m),
            base quaternion xyzw, joint positions (rad or m))``.
    """

    bodies: tuple[tuple[int, tuple[float, ...], tuple[float, ...], tuple[float, ...]], ...]


def snapshot(client: int) -> Snapshot:
    """Record every body's base pose and joint positions (a few microseconds per body)."""
    bodies = []
    for i in range(p.getNumBodies(physicsClientId=client)):
        uid = p.getBodyUniqueId(i, physicsClientId=client)
        pos, orn = p.getBasePositionAndOrientation(uid, physicsClientId=client)
        n = p.getNumJoints(uid, physicsClientId=client)
        joints: tuple[float, ...] = ()
        if n:
            states = p.getJointStates(uid, list(range(n)), physicsClientId=client)
            joints = tuple(float(s[0]) for s in states)
        bodies.append((uid, tuple(pos), tuple(orn), joints))
    return Snapshot(tuple(bodies))


def restore(client: int, snap: Snapshot) -> None:
    """Put every body of ``client`` where ``snap`` saw it (no physics step).

    The client must hold the same bodies (as a world rebuilt from the same
    scenario does).

    Raises:
        SimError: the bodies differ in number or joint count.
    """
    count = p.getNumBodies(physicsClientId=client)
    if count != len(snap.bodies):
        raise SimError(f"cannot restore a snapshot of {len(snap.bodies)} bodies "
                       f"into a world of {count}")
    for uid, pos, orn, joints in snap.bodies:
        if p.getNumJoints(uid, physicsClientId=client) != len(joints):
            raise SimError(f"cannot restore body {uid}: joint count differs")
        p.resetBasePositionAndOrientation(uid, list(pos), list(orn), physicsClientId=client)
        for j, q in enumerate(joints):
            p.resetJointState(uid, j, q, physicsClientId=client)
