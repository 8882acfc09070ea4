"""`tvblf render`: offscreen MuJoCo pictures of the arm in a run's logged states (frames, a strip, a video)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer


def _size(text: str, option: str) -> tuple[int, int]:
    from tvblf_cli.errors import TvblfError

    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise TvblfError(f"{option}: {text!r} is not WIDTHxHEIGHT, e.g. 1280x960") from None
    if not (16 <= w <= 4096 and 16 <= h <= 4096):
        raise TvblfError(f"{option}: {text!r}: width and height must be within 16..4096 pixels")
    return w, h


def render(
    log: Annotated[Path, typer.Argument(help="Run log (.h5)", show_default=False)],
    times: Annotated[Optional[str], typer.Option(
        "--times", "-t", help="Times in s, comma-separated, e.g. 4.5,9,14 (default: start, middle and end of the "
                              "first disturbance window, else 4 evenly spaced over the run)", show_default=False)] = None,
    out: Annotated[Optional[Path], typer.Option(
        "--out", "-o", help="Output folder (default: beside the log, <name>/render/)", show_default=False)] = None,
    video: Annotated[Optional[Path], typer.Option(
        "--video", help="Also write an MP4 of the whole run (needs the optional video extra: imageio, imageio-ffmpeg)", show_default=False)] = None,
    size: Annotated[str, typer.Option("--size", help="Frame size WIDTHxHEIGHT in pixels")] = "1280x960",
    camera: Annotated[str, typer.Option(
        "--camera", help="'auto' (frames the arm over the rendered states) or a camera of the model, e.g. overview")
    ] = "auto",
    ghost: Annotated[bool, typer.Option("--ghost", help="Overlay the reference pose θd as a translucent arm")] = False,
    path: Annotated[bool, typer.Option("--path", help="Draw the desired flange path (the log's task/flange_pos_d) "
                                                      "as a thin orange line")] = False,
    fps: Annotated[float, typer.Option("--fps", help="Video frame rate")] = 30.0,
    speed: Annotated[float, typer.Option("--speed", help="Video playback speed (x real time)")] = 1.0,
    video_size: Annotated[str, typer.Option("--video-size", help="Video size WIDTHxHEIGHT (multiples of 16)")] = "640x480",
) -> None:
    """Render the arm in the logged states: one PNG per time, a strip figure of them all, optionally a video."""
    from tvblf_cli.errors import TvblfError

    width, height = _size(size, "--size")
    vw, vh = _size(video_size, "--video-size")
    if not (0 < fps <= 240):
        raise TvblfError(f"--fps: {fps:g} is outside the allowed range (0, 240]")
    if not (0 < speed <= 100):
        raise TvblfError(f"--speed: {speed:g} is outside the allowed range (0, 100]")
    from tvblf_cli.figures import render as rnd

    if video is not None:
        rnd.check_video(video, vw, vh)
    rnd.ensure_gl_backend()  # before mujoco is imported
    from tvblf_cli.logs import check_writable, read_log
    from tvblf_cli.figures import save_figure

    run_log = read_log(log, datasets=rnd.datasets_to_read(log))
    if len(run_log.time) == 0:  # e.g. a run that diverged before its first step: a valid log, nothing to draw
        raise TvblfError(f"{log}: the log has no rows to render (status {run_log.status!r})")
    wanted = rnd.parse_times(times) if times is not None else rnd.default_times(run_log)
    target = out if out is not None else log.parent / run_log.name / "render"
    if path:
        rnd.desired_path(run_log)  # a log without it: one line, before anything is rendered
    frames = rnd.render_frames(run_log, wanted, width, height, camera=camera, ghost=ghost, path=path)
    check_writable(target)
    for i, frame in enumerate(frames):
        path = rnd.save_png(frame.image, target / f"frame{i + 1:02d}_t{frame.time:07.3f}.png")
        typer.echo(str(path))
    status = "" if run_log.status == "completed" else f" [{run_log.status.upper()}]"
    fig = rnd.strip_figure(frames, f"{run_log.name} ({run_log.controller}){status}")
    typer.echo(str(save_figure(fig, target / "frames.png", "png", 300)))
    if video is not None:
        typer.echo(str(rnd.write_video(run_log, video, fps=fps, speed=speed, width=vw, height=vh, camera=camera,
                                       ghost=ghost, path_line=path)))
