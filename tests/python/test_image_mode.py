"""Image mode (issue 3): rendered AprilTag, ViSP's detector, a camera slower than the control loop."""
import json

import numpy as np
import pytest

from visp_active import (CameraSettings, ImageFaults, ImageSensor, ImageSettings, PaperExperiment, Scenario,
                         TagDetector, TagScene, load_config)
from visp_active.cli import main
from visp_active.config import default_texture
from visp_active.plots import rotation_from_theta_u


@pytest.fixture(scope="module", params=[60.0, 30.0], ids=["60Hz", "30Hz"])
def image_run(request):
    return PaperExperiment.from_config(mode="image", camera_rate=request.param).run()


def test_every_case_converges_on_the_measured_corners(image_run):
    for key, m in image_run.metrics()["cases"].items():
        assert m["status"] == "completed", m["message"]
        assert m["nu_final"] <= 5e-3 * m["nu0"], key
        # the true projection is reported too; it stays within the detector's sub-pixel bias of the goal
        assert m["nu_true_final"] <= 1e-2 * m["nu0"], key


def test_active_estimation_beats_the_passive_observer(image_run):
    m = image_run.metrics()["cases"]
    assert m["1"]["t_z_20pct"] is not None and m["1"]["t_z_20pct"] <= 1.5
    assert m["1"]["z_3s"] <= m["2"]["z_3s"] / 3


def test_frames_arrive_at_the_camera_rate(image_run):
    r = image_run.results[2]
    expected = image_run.image.rate * image_run.scenario.duration + 1
    assert r.frames == pytest.approx(expected, abs=1)
    assert r.frame.sum() == r.detections == r.frames  # nothing dropped by default: every frame detected


def test_image_outputs(tmp_path):
    exp = PaperExperiment.from_config(mode="image").run(cases=[1, 4])
    paths = exp.save(tmp_path)
    for name in ("metrics.json", "cases.csv", "fig1.png", "trajectories.png", "frames/case1_first.png",
                 "frames/case1_switch.png", "frames/case1_last.png"):
        assert paths[name].stat().st_size > 0, name
    doc = json.loads(paths["metrics.json"].read_text())
    assert doc["mode"] == "image" and doc["camera_rate"] == 60.0
    assert "nu_true_final" in doc["cases"]["1"]


@pytest.mark.parametrize("startup_timeout", [0.0, 0.2])
def test_tag_partly_outside_the_image_ends_target_lost_with_files(tmp_path, capsys, startup_timeout):
    """A tag never detected: the servo waits for its first frame, the whole run (startup_timeout 0,
    the default) or startup_timeout seconds, then the case is target_lost, saying so."""
    out = tmp_path / "lost"
    config = tmp_path / "c.toml"
    config.write_text(f"[tracking]\nstartup_timeout = {startup_timeout}\n[simulation]\nduration = 1.0\n")
    assert main(["paper", "--mode", "image", "--out", str(out), "--config", str(config), "--initial-pose", "0.25",
                 "0", "0.65", "0", "0", "0"]) == 1
    doc = json.loads((out / "metrics.json").read_text())
    for m in doc["cases"].values():
        assert m["status"] == "target_lost" and "never detected" in m["message"]
        # lost at the timeout, 1 ms after the 0.2 s (the first period past it); or never declared lost
        assert m["t_lost"] == (pytest.approx(0.201, abs=1e-9) if startup_timeout else None), m["message"]
    assert (out / "cases.csv").stat().st_size > 0 and (out / "fig1.png").stat().st_size > 0
    assert "never detected" in capsys.readouterr().err


# Poses of the user box where case 1 diverged at 30 Hz while L' took the observer's catch-up of each
# frame's innovation (30 times the innovation in one step) as a rate: the twist got a kick at every
# frame and grew in the alignment phase. L' needs the innovation at its rate (Observer::chiHatRate),
# held between frames.
@pytest.mark.parametrize("pose", [[0.0096, 0.0095, 0.6169, -13.2243, 10.6587, 15.5408],
                                  [0.043, -0.0491, 0.725, 16.5827, -5.0267, -23.6849]], ids=["pose_a", "pose_b"])
def test_case_1_at_30_hz_converges_where_frame_catch_ups_kicked_the_twist(pose):
    config = load_config({"poses": {"initial": pose}, "camera": {"rate": 30.0}})
    m = PaperExperiment(config.scenario, mode="image", image=config.image).run(cases=[1]).metrics()["cases"]["1"]
    assert m["status"] == "completed", m["message"]
    assert m["nu_final"] <= 5e-3 * m["nu0"]  # issue 3's bound in image mode


def test_dropped_frames_and_noise_are_survived():
    config = load_config(camera_rate=60)
    config.image.drop_rate = 0.3
    config.image.faults.noise_sigma = 4.0
    config.image.faults.blur_sigma = 0.7
    exp = PaperExperiment(config.scenario, mode="image", image=config.image).run(cases=[1])
    r = exp.results[1]
    assert r.status == "completed", r.message
    assert 0.55 * r.frames < r.detections < 0.85 * r.frames  # about 30 % dropped
    assert r.metrics()["nu_final"] <= 5e-3 * r.metrics()["nu0"]


def test_scene_and_detector_from_python():
    cam = CameraSettings()
    scene = TagScene(default_texture(), 0.10, cam)
    sc = Scenario()
    image = scene.render(sc.cdMo)
    assert image.shape == (480, 640) and image.dtype == np.uint8
    s, corners = TagDetector(cam.px, cam.py, cam.u0, cam.v0).detect(image)
    s_true, _ = sc.project(sc.cdMo)
    np.testing.assert_allclose(s, s_true, atol=1.0 / cam.px)  # edges on pixel centres here: within 1 px
    assert TagDetector(cam.px, cam.py, cam.u0, cam.v0).detect(np.full((480, 640), 128, np.uint8)) is None


def test_window_search_from_python():
    cam = CameraSettings()
    sc = Scenario()
    image = TagScene(default_texture(), 0.10, cam).render(sc.cMo)
    detector = TagDetector(cam.px, cam.py, cam.u0, cam.v0)
    s, corners = detector.detect(image)
    (u_min, v_min), (u_max, v_max) = corners.min(axis=0) - 40, corners.max(axis=0) + 40
    s_window, corners_window = detector.detect(image, window=(u_min, v_min, u_max, v_max), decimation=2.0)
    np.testing.assert_allclose(corners_window, corners, atol=0.5)  # both within 0.2 px RMS of the truth
    assert detector.detect(image, window=(0, 0, 60, 60)) is None  # the tag is not there
    with pytest.raises(ValueError, match="window"):
        detector.detect(image, window=(0, 0, 60))


def test_sizes_the_renderer_and_detector_cannot_take_are_refused(tmp_path):
    """These crashed the interpreter (SIGSEGV, SIGFPE, an assertion in the AprilTag library)."""
    detector = TagDetector(800.0, 800.0, 320.0, 240.0)
    for shape in [(0, 0), (1, 1), (2, 2), (0, 10), (3, 640)]:
        assert detector.detect(np.full(shape, 17, np.uint8)) is None, shape
    assert TagDetector.min_image_side(1.0) == 4
    with pytest.raises(ValueError, match="32767"):
        detector.detect(np.full((4, TagDetector.MAX_IMAGE_SIDE + 1), 128, np.uint8))
    cam = CameraSettings()
    cam.width = 32768
    with pytest.raises(ValueError, match=r"camera\.width.*\[16, 32767\]"):
        cam.validate()
    faults = ImageFaults()
    faults.blur_sigma = 85.0
    with pytest.raises(ValueError, match=r"faults\.blur_sigma"):
        TagScene(default_texture(), 0.10, CameraSettings(), faults)
    for text, key in [("[camera]\nwidth = 32768\n", "camera.width"),
                      ("[faults]\nblur_sigma = 85\n", "faults.blur_sigma")]:
        path = tmp_path / "bad.toml"
        path.write_text(text)
        with pytest.raises(ValueError, match=key.replace(".", r"\.")):
            load_config(path)


def test_rotation_helper_matches_visp():
    M = Scenario.pose_from_degrees(0.1, -0.2, 0.7, 10, -25, 40)
    tu = np.radians(Scenario.pose_to_degrees(M)[3:])
    np.testing.assert_allclose(rotation_from_theta_u(tu), M[:3, :3], atol=1e-12)


def test_bad_image_settings_are_rejected(tmp_path):
    for text, key in [("[camera]\nrate = 0\n", "camera.rate"), ("[faults]\ndrop_rate = 1.5\n", "faults.drop_rate"),
                      ("[detector]\ndecimation = 0.5\n", "detector.decimation"),
                      ("[camera]\npx = -800\n", "camera.px")]:
        path = tmp_path / "bad.toml"
        path.write_text(text)
        with pytest.raises(ValueError, match=key.replace(".", r"\.")):
            load_config(path)
    settings = ImageSettings()
    settings.texture = str(tmp_path / "missing.png")
    with pytest.raises(RuntimeError, match="missing.png"):
        ImageSensor(settings, Scenario().camera, Scenario().points)
    square = Scenario()
    square.points = np.array([[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0], [0.1, 0.1, 0.0]])
    settings.texture = default_texture()
    with pytest.raises(ValueError, match="target.points"):
        ImageSensor(settings, square.camera, square.points)


def test_benchmark_loops_take_each_search_path():
    from visp_active import bench

    roi = bench.image_loop(1, duration=0.5, search_window=True)
    whole = bench.image_loop(1, duration=0.5)
    assert roi["found_in_window"] > 0.9  # all frames but the first, which has no prediction
    assert whole["found_in_window"] == 0


def test_a_run_that_never_detects_the_tag_is_an_outcome_not_a_crash(tmp_path, capsys):
    # A blur of 80 px hides the tag in every frame: no feature is ever measured, nu0 is unknown.
    # That is an outcome (exit 1, said per case: target_lost, never detected), not an internal error.
    from visp_active.cli import main

    config = tmp_path / "blur.toml"
    config.write_text("[faults]\nblur_sigma = 80.0\n[simulation]\nduration = 0.05\n")
    assert main(["paper", "--mode", "image", "--config", str(config), "--out", str(tmp_path / "o"),
                 "--no-progress"]) == 1
    assert capsys.readouterr().err.count("target_lost: the target was never detected in the 0.05 s of the run") == 4
