"""One thread at a time per simulation: the guard every call of the bound classes goes through.

CaseSimulation.run() and run_steps() release the GIL while they run, and take the simulation, its
log, servo (with its observer, switching and criterion), sensor and robot for their thread
(visp_active::ExclusiveUse): another thread's run of any of them raises RuntimeError in C++. Here
every other method and property of those classes is wrapped so that a call from another thread
while they are taken raises RuntimeError too, instead of reading or writing what the run is
changing. The other classes hold the GIL for the whole of every call: the interpreter serialises
them, and they are safe to share between threads.
"""
from __future__ import annotations

import functools
import sys

# The strict array casters (python/src/casters.h) look numpy.ma.MaskedArray up on their first call,
# inside a C++ function-local static: were numpy.ma imported there, the import would release the
# GIL while the static's guard is held, and a second thread entering the same caster would wait for
# the guard holding the GIL: a deadlock. Every compiled module imports this one as it loads (after
# numpy), so numpy.ma is imported here, before any caster runs, and their lookup imports nothing.
import numpy.ma  # noqa: E402,F401

GUARDED = ("CaseSimulation", "CaseLog", "ActiveServo", "Observer", "SwitchingPhases", "ActivationCriterion",
           "FeatureSensor", "GeometricSensor", "ImageSensor", "Robot", "FreeCamera", "Viper850Robot")


def _refuse(obj) -> None:
    # visp_active._core is loaded: every guarded class's module imports it first
    if sys.modules["visp_active._core"]._in_use_elsewhere(obj._address):
        raise RuntimeError(f"this {type(obj).__name__} is being run by another thread (CaseSimulation.run): one "
                           f"thread at a time per simulation, its servo, sensor and robot")


def _wrap(function):
    @functools.wraps(function)
    def guarded(self, *args, **kwargs):
        _refuse(self)
        return function(self, *args, **kwargs)

    return guarded


def guard(cls) -> None:
    """Wraps the methods and properties ``cls`` itself defines (not those it inherits: they are
    wrapped on the class that defines them)."""
    for name, attr in list(vars(cls).items()):
        if name in ("_address", "__init__", "__new__", "__repr__", "__getstate__", "__setstate__", "__doc__",
                    "__module__", "__dict__", "__weakref__") or name.startswith("__pybind11"):
            continue
        if isinstance(attr, property):
            setattr(cls, name, property(_wrap(attr.fget) if attr.fget else None,
                                        _wrap(attr.fset) if attr.fset else None, None, attr.__doc__))
        elif callable(attr) and not isinstance(attr, (staticmethod, classmethod, type)):
            setattr(cls, name, _wrap(attr))


def guard_module(module) -> None:
    """Guards the GUARDED classes ``module`` defines: called by each compiled module as it loads."""
    for name in GUARDED:
        cls = getattr(module, name, None)
        if isinstance(cls, type) and cls.__module__ == module.__name__:
            guard(cls)
