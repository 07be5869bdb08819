"""Source against retargeted keypoints, and joint curves."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from gaitstack_retarget.retarget_pipeline import RetargetResult


def plot_retarget(result: RetargetResult, path: Path, title: str = "") -> Path:
    t = np.arange(len(result.q)) / result.fps
    k = len(result.keypoint_names)
    fig, axes = plt.subplots(k + 1, 1, figsize=(10, 2.0 * (k + 1)), sharex=True)
    for i, name in enumerate(result.keypoint_names):
        ax = axes[i]
        for c, axis in enumerate("xyz"):
            line = ax.plot(t, result.source_keypoints[:, i, c], "--", lw=1, label=f"source {axis}")[0]
            ax.plot(t, result.robot_keypoints[:, i, c], color=line.get_color(), lw=1.4, label=f"robot {axis}")
        ax.set_ylabel(f"{name}\n[m]", fontsize=8)
        ax.grid(alpha=0.3)
    axes[0].legend(ncol=6, fontsize=7, loc="upper right")
    for j, name in enumerate(result.joint_names):
        axes[-1].plot(t, result.q[:, j], lw=0.8, label=name)
    axes[-1].set_ylabel("joints [rad]")
    axes[-1].legend(ncol=6, fontsize=6, loc="upper right")
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title(title or f"retarget ({result.method})")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def render_playback(result: RetargetResult, mjcf: Path, path: Path, joint_qpos: np.ndarray, fps: float = 30.0) -> Path:
    """Kinematic playback video: qpos set frame by frame, nothing simulated."""
    import imageio.v2 as imageio
    import mujoco

    model = mujoco.MjModel.from_xml_path(str(mjcf))
    data = mujoco.MjData(model)
    frames = []
    with mujoco.Renderer(model, 360, 480) as renderer:
        cam = mujoco.MjvCamera()
        cam.distance, cam.elevation, cam.azimuth = 3.5, -15.0, 90.0
        for i in range(len(result.q)):
            data.qpos[:3] = result.root_pos[i]
            data.qpos[3:7] = result.root_quat[i]
            data.qpos[joint_qpos] = result.q[i]
            mujoco.mj_kinematics(model, data)
            cam.lookat[:] = data.qpos[:3]
            renderer.update_scene(data, camera=cam)
            frames.append(renderer.render().copy())
    imageio.mimwrite(path, frames, fps=fps, macro_block_size=1)
    return path
