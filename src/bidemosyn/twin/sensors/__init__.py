"""Sensor models applied where the twin renders a capture (docs/sensors.md).

``SENSORS`` is the explicit registry, name -> model class: ``ideal`` (the clean render),
``d435`` (a RealSense D435 applied to the render) and ``stereo`` (SGBM on a rendered pair).
"""

from __future__ import annotations

from ...errors import UnknownNameError
from .base import SensedFrame, SensorModel, capture_seed, seed_from_meta
from .capture import sense_capture
from .d435 import D435Config, D435Sensor
from .ideal import IdealSensor
from .stereo import StereoConfig, StereoSensor

SENSORS: dict[str, type] = {"ideal": IdealSensor, "d435": D435Sensor, "stereo": StereoSensor}
SENSOR_NAMES = tuple(SENSORS)
DEFAULT_SENSOR = "ideal"


def make_sensor(name: str) -> SensorModel:
    """The sensor model ``name`` with its default configuration; an unknown name raises
    :class:`~bidemosyn.errors.UnknownNameError` listing the valid names."""
    if name not in SENSORS:
        raise UnknownNameError("sensor", name, SENSOR_NAMES)
    return SENSORS[name]()


__all__ = ["DEFAULT_SENSOR", "SENSORS", "SENSOR_NAMES", "D435Config", "D435Sensor", "IdealSensor", "SensedFrame",
           "SensorModel", "StereoConfig", "StereoSensor", "capture_seed", "make_sensor", "seed_from_meta", "sense_capture"]
