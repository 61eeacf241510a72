"""Pinhole model (5.5)-(5.6): K from the focal angles, projection, rays, the T axes."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pipeline.vision.camera import T, camera_from_fov, centred, ground, project, rays


def test_k_from_focal_angles(cam):
    assert cam.fx == pytest.approx(1640 / np.tan(np.radians(22.7)))
    assert cam.fy == pytest.approx(1232 / np.tan(np.radians(15.55)))
    assert (cam.cx, cam.cy) == (1639.5, 1231.5)
    assert cam.fx / cam.fy == pytest.approx(0.8855, abs=1e-4)  # the seed's angles: non-square pixels
    real = camera_from_fov(3280, 2464, np.radians(62.2), np.radians(48.8))
    assert real.fx / real.fy == pytest.approx(1.0, abs=2e-3)   # the real Pi V2 spec: square pixels


def test_t_is_a_rotation_and_nadir_axes(cam):
    assert np.allclose(T @ T.T, np.eye(3)) and np.linalg.det(T) == pytest.approx(1.0)
    c = np.array([0.0, 0.0, 5.0])
    uv = project(cam, np.array([[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]), c)
    assert np.allclose(uv[0], [cam.cx, cam.cy])
    assert uv[1, 0] - cam.cx == pytest.approx(cam.fx / 5)      # world +y -> image right
    assert uv[2, 1] - cam.cy == pytest.approx(cam.fy / 5)      # world +x -> image down
    xp = centred(cam, uv)
    assert np.allclose(xp[0], 0) and xp[2, 1] == pytest.approx(-cam.fy / 5)  # (5.6): y up


@settings(max_examples=50, deadline=None)
@given(st.floats(-1.5, 1.5), st.floats(-1.0, 1.0), st.floats(-0.5, 0.5), st.floats(1.0, 8.0))
def test_rays_invert_projection(cam, x, y, z, h):
    c = np.array([0.1, -0.2, h + 0.6])
    p = np.array([[x, y, z]])
    depth = c[2] - z
    back = c + depth * rays(cam, project(cam, p, c))[0]
    assert np.allclose(back, p[0], atol=1e-12)
    assert np.allclose(ground(cam, project(cam, p, c), depth)[0], p[0, :2] - c[:2], atol=1e-12)


def test_bad_camera_parameters():
    with pytest.raises(ValueError):
        camera_from_fov(0, 2464, 0.8, 0.5)
    with pytest.raises(ValueError):
        camera_from_fov(3280, 2464, 0.8, -0.5)
    with pytest.raises(ValueError):
        project(camera_from_fov(10, 10, 1, 1), np.array([[0, 0, 6.0]]), np.array([0, 0, 5.0]))


def test_scaled_keeps_the_rays(cam):
    s = cam.scaled(0.25)
    assert (s.width, s.height) == (820, 616)
    p = np.array([[0.3, -0.4, 0.1]])
    c = np.array([0, 0, 5.0])
    uv, uv_s = project(cam, p, c), project(s, p, c)
    assert np.allclose((uv + 0.5) * 0.25 - 0.5, uv_s)
