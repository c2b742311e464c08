"""visp-active: IBVS coupled online with active structure from motion, on ViSP.

The C++ classes (``visp_active._core``) mirror the paper's equations one to one:
SfmModel (1), Observer (2), SecondOrderIbvs (3), NormTask (4), ActiveCost, ActivationCriterion,
AlignmentTask, SwitchingPhases; ActiveServo, the whole controller; the robots FreeCamera and
Viper850Robot; Scenario and CaseSimulation (sensor -> ActiveServo -> robot); TagScene, TagDetector
and the sensors of image mode. PaperExperiment runs the paper's four cases.
"""
from importlib.metadata import version as _version

__version__ = _version("visp-active")

from ._core import (
    ActiveServo,
    ControlLaw,
    MotionLimits,
    ServoStatus,
    UnreachablePose,
    servo_status_name,
    DepthSource,
    FreeCamera,
    Robot,
    RobotKind,
    RobotSettings,
    ServoSettings,
    Viper850Robot,
    case_depth_source,
    case_law,
    make_robot,
    robot_kind_from_name,
    robot_kind_name,
    ActivationCriterion,
    ActiveCost,
    CameraSettings,
    DetectorSettings,
    FeatureSensor,
    GeometricSensor,
    ImageFaults,
    ImageSensor,
    ImageSettings,
    TagDetector,
    TagScene,
    AlignmentTask,
    Case,
    CaseLog,
    CaseSimulation,
    InteractionMatrix,
    NormTask,
    Observer,
    Phase,
    Scenario,
    SecondOrderIbvs,
    SfmModel,
    SwitchingPhases,
    case_name,
    phase_name,
)
from . import _threads  # noqa: F401  (one thread at a time per simulation: guards the bound classes)
from .config import Config, ConfigError, load_config, load_scenario, scenario_to_toml
from .experiment import PaperExperiment
from .results import CaseResult
from .study import Study, StudySpec

__all__ = [
    "ActiveServo", "ControlLaw", "MotionLimits", "ServoStatus", "UnreachablePose", "servo_status_name", "DepthSource", "FreeCamera", "Robot", "RobotKind", "RobotSettings", "ServoSettings",
    "Viper850Robot", "case_depth_source", "case_law", "make_robot", "robot_kind_from_name", "robot_kind_name",
    "ActivationCriterion", "ActiveCost", "AlignmentTask", "CameraSettings", "Config", "DetectorSettings",
    "FeatureSensor", "GeometricSensor", "ImageFaults", "ImageSensor", "ImageSettings", "TagDetector", "TagScene",
    "load_config", "Case", "CaseLog", "CaseResult", "CaseSimulation",
    "ConfigError", "InteractionMatrix", "NormTask", "Observer", "PaperExperiment", "Phase", "Scenario",
    "SecondOrderIbvs", "SfmModel", "SwitchingPhases", "case_name", "load_scenario", "phase_name",
    "scenario_to_toml", "Study", "StudySpec",
]
