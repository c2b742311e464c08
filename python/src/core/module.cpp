// visp_active._core, the method (visp_active::core): one binding file per C++ class, mirroring it.
#include "module.h"

namespace py = pybind11;

void bindSfmModel(py::module_ &m);
void bindInteractionMatrix(py::module_ &m);
void bindObserver(py::module_ &m);
void bindSecondOrderIbvs(py::module_ &m);
void bindNormTask(py::module_ &m);
void bindAlignmentTask(py::module_ &m);
void bindActiveCost(py::module_ &m);
void bindActivationCriterion(py::module_ &m);
void bindSwitchingPhases(py::module_ &m);
void bindCameraSettings(py::module_ &m);
void bindServoSettings(py::module_ &m);
void bindMotionLimits(py::module_ &m);
void bindTwistProjection(py::module_ &m);
void bindOrbitExcitation(py::module_ &m);
void bindActiveServo(py::module_ &m);
void bindFeatureSensor(py::module_ &m);
void bindTargetPoints(py::module_ &m);
void bindExclusiveUse(py::module_ &m);

PYBIND11_MODULE(_core, m)
{
  m.doc() = "visp_active::core: IBVS coupled with active structure from motion (Spica, Robuffo Giordano, Chaumette)";
  bindSfmModel(m);
  bindInteractionMatrix(m);
  bindObserver(m);
  bindSecondOrderIbvs(m);
  bindNormTask(m);
  bindAlignmentTask(m);
  bindActiveCost(m);
  bindActivationCriterion(m);
  bindCameraSettings(m);
  bindServoSettings(m);
  bindSwitchingPhases(m);
  bindMotionLimits(m);
  bindTwistProjection(m);
  bindOrbitExcitation(m);
  bindActiveServo(m);
  bindFeatureSensor(m);
  bindTargetPoints(m);
  bindExclusiveUse(m);
  visp_active_py::finishModule(m);
}
