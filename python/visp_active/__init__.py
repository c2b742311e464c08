"""visp-active: IBVS coupled online with active structure from motion, on ViSP.

The C++ classes (``visp_active._core``) mirror the paper's equations one to one:
SfmModel (1), Observer (2), SecondOrderIbvs (3), NormTask (4), ActiveCost, ActivationCriterion,
AlignmentTask, SwitchingPhases, Scenario, CaseSimulation; TagScene, TagDetector and the sensors of
image mode. PaperExperiment runs the paper's four cases.
"""
from ._core import (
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
from .config import Config, ConfigError, load_config, load_scenario, scenario_to_toml
from .experiment import PaperExperiment
from .results import CaseResult

__version__ = "0.1.0"

__all__ = [
    "ActivationCriterion", "ActiveCost", "AlignmentTask", "CameraSettings", "Config", "DetectorSettings",
    "FeatureSensor", "GeometricSensor", "ImageFaults", "ImageSensor", "ImageSettings", "TagDetector", "TagScene",
    "load_config", "Case", "CaseLog", "CaseResult", "CaseSimulation",
    "ConfigError", "InteractionMatrix", "NormTask", "Observer", "PaperExperiment", "Phase", "Scenario",
    "SecondOrderIbvs", "SfmModel", "SwitchingPhases", "case_name", "load_scenario", "phase_name",
    "scenario_to_toml",
]
