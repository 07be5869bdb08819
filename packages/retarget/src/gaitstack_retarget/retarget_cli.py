"""``gaitstack retarget CLIP --robot humanoid22 --method ik|joint-map --out FILE``."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from gaitstack import GaitstackError

REPORTED = (
    "joint_limit_violations",
    "rms_keypoint_error_m",
    "floor_shift_m",
    "stance_sliding_m_per_s",
    "stance_hovering_m",
    "pelvis_heading_error_deg",
    "time_per_frame_s",
)
"""The figures every run prints (the retarget report's columns)."""


def add_retarget_command(app: typer.Typer) -> None:
    @app.command("retarget")
    def retarget_cmd(
        clip: Annotated[Path, typer.Argument(help="DeepMimic .txt, .bvh or .amc clip")],
        robot: Annotated[str, typer.Option(help="registered robot")] = "humanoid22",
        method: Annotated[str, typer.Option(help="ik or joint-map")] = "ik",
        out: Annotated[Path, typer.Option(help="output reference (.npz)")] = Path("reference.npz"),
        skeleton: Annotated[Path | None, typer.Option(help="DeepMimic character or ASF file")] = None,
        foot_lock: Annotated[bool, typer.Option("--foot-lock/--no-foot-lock", help="pin stance feet (ik)")] = False,
        clean: Annotated[str, typer.Option(help="outlier rule: deviation, values or none")] = "deviation",
        crop: Annotated[str, typer.Option(help="'auto' (stationary ends), 'none' or START:END frames")] = "auto",
        video: Annotated[bool, typer.Option("--video/--no-video", help="kinematic playback MP4")] = False,
        slope: Annotated[float, typer.Option("--slope", help="derive the motion on an incline [deg] (ik)")] = 0.0,
        crouch: Annotated[
            float, typer.Option("--crouch", help="derive a crouched version: pelvis and hands lowered by this [m] (ik)")
        ] = 0.0,
        fps: Annotated[
            float | None, typer.Option(help="resample the clip to this rate [frames/s] (default: the clip's own)")
        ] = None,
        amc_fps: Annotated[
            float, typer.Option(help="frame rate of an AMC clip, which the file does not record [frames/s]")
        ] = 120.0,
        mapping: Annotated[
            Path | None,
            typer.Option(
                help="mapping TOML (packages/retarget/README.md, 'Mapping files') instead of the robot's retarget/roles.toml"
            ),
        ] = None,
    ) -> None:
        """Retarget a human clip onto a robot; writes the .npz reference, a plot and optionally a video."""
        import json

        from gaitstack import RobotDescription, get_registry

        from gaitstack_retarget.clip_loading import load_clip
        from gaitstack_retarget.preprocessing import clean_clip, stationary_crop
        from gaitstack_retarget.reference_file import save_reference
        from gaitstack_retarget.retarget_plots import plot_retarget, render_playback

        registry = get_registry()
        robot_desc = RobotDescription.from_folder(registry.get("robots", robot, where="--robot").folder)
        spec = registry.get("retargeters", method, where="--method")
        source = load_clip(clip, skeleton=skeleton, amc_fps=amc_fps)
        if crop == "auto":
            source = source.crop(*stationary_crop(source))
        elif crop != "none":
            try:
                a, b = (int(v) for v in crop.split(":"))
            except ValueError:
                raise GaitstackError(f"--crop expects auto, none or START:END, got '{crop}'", where="--crop") from None
            source = source.crop(a, b)
        if clean != "none":
            source, _ = clean_clip(source, clean)  # type: ignore[arg-type]
        if fps is not None:
            source = source.resample(fps)
        for flag, value in (("--slope", slope), ("--crouch", crouch)):
            if value and method != "ik":
                raise GaitstackError(f"{flag} needs --method ik", where=flag)
        params = {"foot_lock": foot_lock, "slope_deg": slope, "crouch_depth": crouch} if method == "ik" else {}
        if mapping is not None:
            params["mapping"] = str(mapping)
        result = spec.factory(spec.params.model_validate(params)).retarget(source, robot_desc)
        result.metrics["outlier_mode"] = clean
        path = save_reference(result, robot, out)
        plot = plot_retarget(result, out.with_suffix(".png"), title=f"{clip.name} -> {robot} ({method})")
        if video:
            import mujoco

            model = mujoco.MjModel.from_xml_path(str(robot_desc.mjcf_path))
            qpos_adr = [
                model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j)]
                for j in robot_desc.joint_names
            ]
            render_playback(result, robot_desc.mjcf_path, out.with_suffix(".mp4"), qpos_adr, result.fps)
        m = result.metrics
        typer.echo(f"skeleton: {m['source_skeleton']}")
        if m.get("source_rest_pose"):
            rest = m["source_rest_pose"]
            swings = ", ".join(f"{k} {v:g} deg" for k, v in rest["segment_swing_deg"].items()) or "none"
            facing = round(rest["facing_deg"]) or 0  # no "-0"
            typer.echo(f"rest pose: faced {facing:+d} deg from +x; segments swung onto the canonical pose: {swings}")
        typer.echo(json.dumps({k: m[k] for k in REPORTED if k in m}, default=float))
        typer.echo(f"reference: {path}; plot: {plot}")
