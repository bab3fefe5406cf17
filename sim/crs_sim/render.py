"""Pictures of the simulated world: still frames and an animated GIF of a run.

Frames come from PyBullet's software renderer (``ER_TINY_RENDERER``), which
works without a display (DIRECT mode). The camera is aimed at the hole, the
origin of the task frame T, from a pose fixed in T: a little above the surface,
out on the approach side (+x of T) and in front (-y of T), with T's z (the hole
axis) pointing up in the picture. So the pictures look the same whatever the
fixture's orientation in the world W. It frames the shaft and the hole (a view
about 60 mm high at the hole), so the millimetre motions of a run show.

The pictures are a cutaway: the part's wall between the hole and the camera
(the boxes on the -y side of the hole) is drawn transparent
(:func:`cutaway`; visual only, its collision shape stays), so the shaft is
seen inside the hole. :func:`annotate` writes the simulated time and the
running stage on a frame, and :func:`with_inset` adds a close-up
(:data:`CLOSE_UP`) of the hole in a corner.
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
DEFAULT_SIZE: tuple[int, int] = (480, 360)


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

    p_TEye_T: tuple[float, float, float] = (0.012, -0.15, 0.03)
    p_TTarget_T: tuple[float, float, float] = (0.006, 0.0, -0.001)
    fov_deg: float = 25.0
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


CLOSE_UP = Camera(p_TEye_T=(0.0, -0.09, -0.004), p_TTarget_T=(0.0, 0.0, -0.006), fov_deg=14.0)
"""A close-up of the hole through the cut-away wall: the shaft's depth in the hole."""


def cutaway(client: int, body: int, X_WA: Any, hole_side_m: float) -> int:
    """Draw the boxes of ``body`` in front of the hole (on the -y side of A) transparent.

    Visual only: the collision shapes stay, so the physics does not change.

    Args:
        client: PyBullet physics client id.
        body: The part's multibody (its links are the boxes).
        X_WA: Pose of the part frame A (the real hole frame) in W.
        hole_side_m: Side of the hole, m.

    Returns:
        The number of boxes made transparent.
    """
    p_WA, q_WA = pose_to_pq(X_WA)
    R_WA = np.asarray(p.getMatrixFromQuaternion(q_WA.tolist()), dtype=float).reshape(3, 3)
    hidden = 0
    for link in range(p.getNumJoints(body, physicsClientId=client)):
        p_WL = np.asarray(p.getLinkState(body, link, physicsClientId=client)[4], dtype=float)
        y_A = float((R_WA.T @ (p_WL - p_WA))[1])
        if y_A < -0.5 * hole_side_m:
            p.changeVisualShape(body, link, rgbaColor=[0.6, 0.6, 0.65, 0.0],
                                physicsClientId=client)
            hidden += 1
    return hidden


def cutaway_world(world: Any) -> int:
    """:func:`cutaway` of a :class:`crs_sim.world.World`'s part (once per world)."""
    if getattr(world, "_crs_cutaway", False):
        return 0
    n = cutaway(world.client, world.block, world.X_WT_true, world.spec.hole_side_m)
    world._crs_cutaway = True
    return n


def _font(px: int) -> Any:
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=px)
    except TypeError:  # Pillow < 10.1: one bitmap size
        return ImageFont.load_default()


def annotate(rgb: np.ndarray, lines: Sequence[str]) -> np.ndarray:
    """``rgb`` with ``lines`` of text in a dark box at its top left (a copy).

    The text height follows the picture (1/22 of its height, at least 10 px).
    """
    from PIL import Image, ImageDraw

    image = Image.fromarray(rgb, mode="RGB")
    draw = ImageDraw.Draw(image)
    px = max(10, image.height // 22)
    font = _font(px)
    pad = max(3, px // 3)
    widths = [draw.textlength(line, font=font) for line in lines]
    box_w = int(max(widths, default=0)) + 2 * pad
    box_h = len(lines) * (px + pad) + pad
    draw.rectangle((0, 0, box_w, box_h), fill=(20, 20, 28))
    for i, line in enumerate(lines):
        draw.text((pad, pad + i * (px + pad)), line, fill=(255, 255, 255), font=font)
    return np.asarray(image)


def with_inset(main: np.ndarray, inset: np.ndarray, label: str = "close-up") -> np.ndarray:
    """``main`` with ``inset`` pasted at its bottom right, framed and labelled (a copy)."""
    from PIL import Image, ImageDraw

    image = Image.fromarray(main, mode="RGB")
    small = Image.fromarray(inset, mode="RGB")
    border = 3
    x = image.width - small.width - border - 6
    y = image.height - small.height - border - 6
    draw = ImageDraw.Draw(image)
    draw.rectangle((x - border, y - border, x + small.width + border - 1,
                    y + small.height + border - 1), fill=(250, 200, 40))
    image.paste(small, (x, y))
    px = max(10, small.height // 12)
    draw.text((x + 4, y + 2), label, fill=(250, 200, 40), font=_font(px))
    return np.asarray(image)


def _check_visuals(world: Any) -> None:
    """Refuse a world built with ``visuals=False``: its arm would not show.

    Raises:
        SimError: It was.
    """
    if getattr(world, "visuals", True) is False:
        raise SimError("this world was built without its visual meshes (visuals=False), so a picture"
                       " of it would miss the arm; build it with visuals=True to take pictures")


def render_final(world: Any, size: tuple[int, int], camera: "Camera | None" = None) -> np.ndarray:
    """The framed picture of ``world`` now, cut away, with a close-up of the hole inset.

    Args:
        world: A :class:`crs_sim.world.World`.
        size: Picture (width, height), pixels; the inset is 3/8 of it.
        camera: Main camera (the default when None).

    Raises:
        SimError: The world was built without its visual meshes.
    """
    _check_visuals(world)
    cutaway_world(world)
    main = render_rgb(world.client, world.X_WT, size, camera)
    inset_size = (max(8, size[0] * 3 // 8), max(6, size[1] * 3 // 8))
    inset = render_rgb(world.client, world.X_WT, inset_size, CLOSE_UP)
    return with_inset(main, inset)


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
    # One palette for every frame, made (median cut, 128 colours) from the first,
    # middle and last frames side by side: about 4 ms a frame to apply against
    # 25 ms for a palette of each frame's own, and no colour flicker between frames.
    picks = [frames[0], frames[len(frames) // 2], frames[-1]]
    mosaic = Image.fromarray(np.concatenate(picks, axis=1), mode="RGB")
    palette = mosaic.quantize(colors=128, method=Image.Quantize.MEDIANCUT)
    images = [Image.fromarray(f, mode="RGB").quantize(palette=palette) for f in frames]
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
            self.capture(world, tick)
        self.ticks += 1

    def capture(self, world: Any, tick: Any = None) -> None:
        """Take a picture now (also used for the final frame), cut away and annotated.

        With a tick record, the frame shows its simulated time and process.

        Raises:
            SimError: The world was built without its visual meshes.
        """
        _check_visuals(world)
        if hasattr(world, "block"):
            cutaway_world(world)
        rgb = render_rgb(world.client, world.X_WT, self.size, self.camera)
        if tick is not None:
            rgb = annotate(rgb, frame_lines(tick))
        self.frames.append(rgb)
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


def frame_lines(tick: Any) -> list[str]:
    """The overlay text of a frame: simulated time, process and automaton states."""
    lines = [f"t = {float(tick.t_s):6.3f} s"]
    process = str(getattr(tick, "process", "") or "")
    if process:
        lines.append(process if process != "none" else "end of task")
    states = getattr(tick, "states", None) or {}
    if states:
        lines.append("  ".join(f"{d} {st}" for d, st in sorted(states.items())))
    return lines
