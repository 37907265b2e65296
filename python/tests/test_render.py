"""Stills as H x W x 3 uint8 arrays: a recorded instant gives the pixels of the PNG `fssim run`
writes for the same still request; the live state renders from the simulation's own model."""

import matplotlib.image
import numpy as np
import pytest

import fssim
from conftest import scenario


def png_pixels(path):
    """An 8-bit RGB PNG as uint8 (matplotlib reads it as value / 255 in float32)."""
    a = matplotlib.image.imread(str(path))[:, :, :3]
    return np.rint(a * 255.0).astype(np.uint8)


def test_recorded_still_is_the_commands_png(cli, tmp_path):
    path = scenario("default.yaml")  # render: still 'top' at t = 20 s, 640 x 480
    cli("run", path, "-o", tmp_path)
    run = fssim.run(path)
    img = run.render(20.0)
    assert img.shape == (480, 640, 3) and img.dtype == np.uint8
    assert np.array_equal(img, png_pixels(tmp_path / "top_t20.000.png"))
    # Another time and camera: a different picture of the same run.
    other = run.render(5.0, camera="oblique", width=320, height=240)
    assert other.shape == (240, 320, 3) and not np.array_equal(other[:, :, 0], img[:240, :320, 0])
    with pytest.raises(fssim.InputError) as e:
        run.render(25.0)  # outside the recorded span
    assert e.value.key == "times"


def test_live_render():
    sim = fssim.Simulation(scenario("default.yaml"))
    a = sim.render(160, 120, "top")
    sim.advance_to(6.0)
    b = sim.render(160, 120, "top")
    assert a.shape == b.shape == (120, 160, 3) and a.dtype == np.uint8
    assert a.std() > 5.0  # a picture, not a blank frame
    assert not np.array_equal(a, b)  # the arm moved (and the clock)
    c = sim.render(160, 120, {"lookat": [0, 0, 0.2], "distance": 2.0, "azimuth_deg": 45,
                              "elevation_deg": -30}, time=False)
    assert c.shape == (120, 160, 3)
    assert a.flags.writeable and a.base is not None  # owns its pixels (no copy made)
    with pytest.raises(ValueError):
        sim.render(160, 120, "nowhere")
