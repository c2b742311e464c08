"""Benchmarks, measured in one process so that the figures compare: ``visp-active bench``.

Each figure is the median over repeats, with the spread (min, max). Speed is measured here, never
in the tests.
"""
from __future__ import annotations

import statistics
import time

from ._core import Case, CaseSimulation, ImageSensor
from .config import load_config


def _summary(values: list[float]) -> dict:
    return {"median": statistics.median(values), "min": min(values), "max": max(values), "repeats": len(values)}


def image_loop(repeats: int = 5, duration: float = 3.0, rate: float = 60.0) -> dict:
    """Closed-loop image mode, case 1, one thread: frames rendered and detected per second of wall
    time with the control steps in between (1 kHz), and the share of the time in each part."""
    config = load_config(camera_rate=rate)
    config.scenario.duration = duration
    fps, shares = [], {"render": [], "detect": [], "control": []}
    for _ in range(repeats):
        sensor = ImageSensor(config.image, config.scenario)
        sim = CaseSimulation(config.scenario, Case.ACTIVE, sensor)
        start = time.perf_counter()
        sim.run()
        wall = time.perf_counter() - start
        fps.append(sensor.frames / wall)
        shares["render"].append(sensor.render_seconds / wall)
        shares["detect"].append(sensor.detect_seconds / wall)
        shares["control"].append(1 - (sensor.render_seconds + sensor.detect_seconds) / wall)
    return {
        "fps": _summary(fps),
        "share": {k: statistics.median(v) for k, v in shares.items()},
        "resolution": [config.image.camera.width, config.image.camera.height],
        "camera_rate": rate,
        "control_rate": 1 / config.scenario.dt,
    }
