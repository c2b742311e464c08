"""Makes examples/replay-log: the paper's case 1 in image mode with a camera's faults
(scenario.toml: 320 x 240 at 30 Hz, 33 ms late, noise, blur, a dropped frame), recorded as a
sequence, and closed_loop.json, the closed loop's figures that its replay is compared with.

    python examples/replay-log/make_log.py      # visp-active installed; rewrites the recording here
"""
import json
import shutil
import tempfile
from pathlib import Path

from visp_active import PaperExperiment

HERE = Path(__file__).resolve().parent
RECORDING = ("sequence.toml", "frames.csv", "twists.csv", "poses.csv", "images", "complete.toml")


def main() -> None:
    exp = PaperExperiment.from_config(HERE / "scenario.toml", mode="image")
    with tempfile.TemporaryDirectory() as tmp:
        exp.run(cases=(1,), record=Path(tmp) / "recording")
        for name in RECORDING:
            target = HERE / name
            if target.is_dir():
                shutil.rmtree(target)
            target.unlink(missing_ok=True)
            shutil.move(Path(tmp) / "recording" / "case1" / name, target)
    r = exp.results[1]
    m = r.metrics()
    doc = {"case": 1, "frames": r.frames, "detections": r.detections,
           **{key: m[key] for key in ("status", "z0", "z_final", "t_z_10pct", "t_switch", "nu_final")},
           "chi_final": r.chi[-1].tolist(), "chi_hat_final": r.chi_hat[-1].tolist(),
           "depth_error_final": (1 / r.chi_hat[-1] - 1 / r.chi[-1]).tolist()}
    (HERE / "closed_loop.json").write_text(json.dumps(doc, indent=2) + "\n")
    print(f"recorded {r.frames} frames ({r.frames - r.detections} dropped or without the tag) in {HERE}; closed loop: z_final = "
          f"{m['z_final']:.3e}, depth errors {', '.join(f'{e:+.2e}' for e in doc['depth_error_final'])} m")


if __name__ == "__main__":
    main()
