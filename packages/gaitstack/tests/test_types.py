import numpy as np
from gaitstack.types import Path, VelocityCommand, quat_to_matrix, quat_to_rpy
from scipy.spatial.transform import Rotation


def test_quaternion_conversions_match_scipy():
    rng = np.random.default_rng(0)
    for _ in range(50):
        rot = Rotation.random(random_state=rng)
        x, y, z, w = rot.as_quat()
        quat = np.array([w, x, y, z])
        assert np.allclose(quat_to_matrix(quat), rot.as_matrix(), atol=1e-12)
        yaw, pitch, roll = rot.as_euler("ZYX")
        assert np.allclose(quat_to_rpy(quat), [roll, pitch, yaw], atol=1e-9)


def test_path_and_command():
    path = Path.from_list([[0, 0], [3, 4], [3, 5]])
    assert path.length == 6.0
    assert VelocityCommand.from_array(np.array([1, 2, 3])).as_array().tolist() == [1, 2, 3]
    try:
        Path(np.zeros((3, 3)))
    except ValueError as exc:
        assert "(k, 2)" in str(exc)
    else:
        raise AssertionError("a 3-column path must be rejected")
