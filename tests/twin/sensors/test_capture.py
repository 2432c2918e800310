"""Sensor models on a twin scene: ideal is the clean render, seeds reproduce, meta records the model."""

from __future__ import annotations

import numpy as np
import pytest

from bidemosyn.errors import UnknownNameError
from bidemosyn.twin.render import render_capture
from bidemosyn.twin.sensors import SENSOR_NAMES, capture_seed, make_sensor, sense_capture


def test_ideal_is_bit_identical_to_the_render(pouring_scene):
    clean = render_capture(pouring_scene, {"task": "pouring"})
    cap = sense_capture(pouring_scene, make_sensor("ideal"), {"task": "pouring", "seed": 0, "index": 1})
    assert np.array_equal(cap.rgb, clean.rgb) and cap.rgb.dtype == clean.rgb.dtype
    assert np.array_equal(cap.depth, clean.depth, equal_nan=True) and cap.depth.dtype == clean.depth.dtype
    assert np.array_equal(cap.camera.K, clean.camera.K)
    assert cap.meta["sensor"] == {"name": "ideal", "params": {}, "seed": capture_seed(0, 1)}
    assert "sensor" not in clean.meta


def test_d435_capture_is_reproducible_from_its_meta_and_differs_per_index(pouring_scene):
    sensor = make_sensor("d435")
    a = sense_capture(pouring_scene, sensor, {"seed": 3, "index": 7})
    b = sense_capture(pouring_scene, sensor, {"seed": 3, "index": 7})
    c = sense_capture(pouring_scene, sensor, {"seed": 3, "index": 8})
    assert np.array_equal(a.depth, b.depth, equal_nan=True) and np.array_equal(a.rgb, b.rgb)
    assert not np.array_equal(a.depth, c.depth, equal_nan=True)
    assert a.meta["sensor"]["name"] == "d435" and a.meta["sensor"]["params"]["baseline_m"] == 0.05
    assert a.meta["sensor"]["seed"] == capture_seed(3, 7) != capture_seed(3, 8)
    clean = render_capture(pouring_scene)
    ok = np.isfinite(a.depth) & np.isfinite(clean.depth)
    err = np.abs(a.depth[ok] - clean.depth[ok])
    assert 0.002 < np.median(err) < 0.006  # z^2 noise at 0.9-1.6 m
    assert 0.001 < np.mean(~np.isfinite(a.depth)) < 0.1


def test_unknown_sensor_lists_the_valid_names():
    with pytest.raises(UnknownNameError, match="valid names: d435, ideal, stereo"):
        make_sensor("kinect")
    assert set(SENSOR_NAMES) == {"ideal", "d435", "stereo"}
