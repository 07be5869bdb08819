from __future__ import annotations

import pytest
from gaitstack import api
from gaitstack.video import gl_available

GL_OK, GL_WHY = gl_available()


@pytest.mark.render
@pytest.mark.skipif(not GL_OK, reason=f"no offscreen GL context (MUJOCO_GL=egl needs libegl1): {GL_WHY}")
def test_video_is_rendered_offscreen(testbot, manifest_text, tmp_path):
    text = manifest_text(duration=1.0, extra="[run]\nvideo = true\nvideo_fps = 20\nvideo_size = [160, 120]")
    result = api.run(api.loads_manifest(text), out=tmp_path / "run")
    video = tmp_path / "run" / "video.mp4"
    assert video.is_file() and video.stat().st_size > 1000

    import imageio.v2 as imageio

    reader = imageio.get_reader(video)
    count = sum(1 for _ in reader)
    assert 19 <= count <= 22  # 1 s at 20 fps
    assert result.files["video"] == video
