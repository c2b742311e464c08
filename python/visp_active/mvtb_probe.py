"""Times machinevision-toolbox-python's ``IBVS.step()`` in the interpreter that runs this file.

``visp-active bench --mvtb-python PATH`` runs ``PATH mvtb_probe.py`` with the scenario as JSON on
stdin and reads the times as JSON on stdout, so that the toolbox (which pulls opencv-python and
opencv-contrib-python beside our headless OpenCV) lives in its own venv (``make bench-venv``) and
never in the project's. It imports numpy and the toolbox only (not visp_active), inside main(): a missing one is reported
as JSON.
"""
import json
import sys
import time


def main() -> int:
    job = json.load(sys.stdin)
    try:
        import numpy as np
        import machinevisiontoolbox
        from machinevisiontoolbox import IBVS, CentralCamera
        from spatialmath import SE3
    except ImportError as err:
        print(json.dumps({"error": f"machinevision-toolbox-python is not importable here: {err}"}))
        return 0
    P = np.asarray(job["points"]).T  # 3 x N
    camera = CentralCamera.Default()  # f = 8 mm, 10 um pixels: 800 px, as our camera
    s_star = np.asarray(job["s_star"]).reshape(-1, 2).T
    p_d = camera.rho[0] ** -1 * camera.f[0] * s_star + np.c_[camera.pp]
    pose_0 = SE3(np.asarray(job["wMc0"]), check=False)
    dt = job["dt"]
    times = []
    for _ in range(job["repeats"]):
        ibvs = IBVS(camera, P=P, p_d=p_d, pose_0=pose_0, graphics=False, lmbda=0.5 * dt)
        ibvs.init()
        start = time.perf_counter()
        for k in range(job["steps"]):
            ibvs.step(k * dt)
        times.append((time.perf_counter() - start) / job["steps"])
    print(json.dumps({"times": times, "version": getattr(machinevisiontoolbox, "__version__", "unknown"),
                      "python": sys.version.split()[0]}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
