"""visp-active: IBVS coupled online with active structure from motion, on ViSP.

The compiled modules mirror the C++ library's, one class for one class:

- ``visp_active._core`` (visp_active::core, the method): SfmModel (1), Observer (2),
  SecondOrderIbvs (3), NormTask (4), ActiveCost, ActivationCriterion, AlignmentTask,
  SwitchingPhases, ActiveServo (the whole controller), ServoSettings, MotionLimits, FeatureSensor,
  OrbitExcitation, TwistProjection;
- ``visp_active._recording`` (visp_active::recording): Sequence and SequenceRecorder (the format);
- ``visp_active._robots`` (visp_active::robots): Robot, FreeCamera, ArmRobot, Viper850Robot, Afma6Robot,
  RobotSettings;
- ``visp_active._vision`` (visp_active::vision): TagScene, TagDetector, TagTracker, ImageSensor,
  ImageSettings, SequenceReplay (a recording through the servo);
- ``visp_active._simulation`` (visp_active::simulation): Scenario, GeometricSensor,
  CaseSimulation (sensor -> ActiveServo -> robot), CaseMetrics.

Every name is importable from ``visp_active`` itself (``visp_active.Sequence`` is
visp_active.recording's, a subclass of the C++ one with load() and replay()), and each module is
loaded when one of its names is first used: ``import visp_active`` loads none of ViSP, a geometric
run never loads its detection library.

The naming rule of the bindings, one for all: C++ ``camelCase`` members and functions are Python
``snake_case`` (``predictedFeatures()`` -> ``predicted_features``, a number with its unit apart:
``tNu1pct`` -> ``t_nu_1pct``), but ViSP's pose names, which are frames, stay (``cMo``, ``cdMo``,
``fMo``); a const member function without arguments that returns a value (a getter) is a
read-only property, one with arguments or that acts is a method, and its allocation-free
overload (the one filling an output argument) is the same Python function; public data members
are attributes; static member functions are static methods and ``static constexpr`` constants
upper-case class attributes (``Scenario::kMaxSteps`` -> ``Scenario.MAX_STEPS``); enum values are
the C++ names in upper case (``ControlLaw::Active`` -> ``ControlLaw.ACTIVE``); ViSP's vpColVector
and vpMatrix are numpy arrays, vpHomogeneousMatrix a 4x4 array, a default argument is the C++
one. Members deliberately left out are listed, with why, in tests/python/test_bindings_mirror.py,
which checks the rule against every public header.
Above the bindings, PaperExperiment runs the paper's four cases and Study a population of them:
visp_active.studies runs it (the spec, the journal, the runners, the results table) and
visp_active.analysis reads its records (the summary, the claims, compare, the statistics, the
report); each module imports only from the layers below it (tests/python/test_layers.py).
"""
from __future__ import annotations

import importlib

# name -> the module that defines it, loaded on first use
_HOME = {
    "_core": (
        "ActivationCriterion", "ActiveCost", "ActiveServo", "AlignmentTask", "CameraSettings", "ControlLaw",
        "DepthSource", "ExcitationMode", "FeatureSensor", "InteractionMatrix", "MotionLimits", "NormTask", "Observer",
        "OrbitExcitation", "Phase", "SecondOrderIbvs", "ServoSettings", "ServoStatus", "SettingValue", "SfmModel",
        "SwitchingPhases", "TwistProjection", "excitation_mode_from_name", "excitation_mode_name", "phase_name",
        "servo_status_name",
        "square_corners", "square_side",
    ),
    "_recording": ("SequenceRecorder",),
    "_robots": (
        "Afma6Robot", "ArmRobot", "FreeCamera", "Robot", "RobotKind", "RobotSettings", "UnreachablePose",
        "Viper850Robot", "make_robot",
        "robot_kind_from_name", "robot_kind_name",
    ),
    "_vision": ("DetectorSettings", "ImageFaults", "ImageSensor", "ImageSettings", "ReplayLog",
                "SequenceReplay", "TagDetector", "TagScene", "TagTracker"),
    "_simulation": ("Case", "CaseLog", "CaseMetrics", "CaseSimulation", "GeometricSensor", "Scenario",
                    "case_depth_source", "case_law", "case_name"),
    "config": ("Config", "ConfigError", "load_config", "load_scenario", "scenario_to_toml"),
    "experiment": ("PaperExperiment",),
    "recording": ("ReplayResult", "Sequence"),
    "results": ("CaseResult",),
    "study": ("Study", "StudySpec"),
    "analysis.compare": ("Comparison",),
}
_MODULE_OF = {name: module for module, names in _HOME.items() for name in names}
_SUBMODULES = ("_core", "_recording", "_robots", "_vision", "_simulation", "_bench", "analysis", "bench", "cli", "config",
               "experiment", "plots", "recording", "results", "studies", "study", "sweep")

__all__ = sorted(_MODULE_OF) + ["__version__"]


def __getattr__(name: str):
    if name == "__version__":
        from importlib.metadata import version

        value = version("visp-active")
    elif name in _MODULE_OF:
        value = getattr(importlib.import_module(f".{_MODULE_OF[name]}", __name__), name)
    elif name in _SUBMODULES:
        value = importlib.import_module(f".{name}", __name__)
    else:
        raise AttributeError(f"module 'visp_active' has no attribute '{name}'")
    globals()[name] = value  # the next access is a plain lookup
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
