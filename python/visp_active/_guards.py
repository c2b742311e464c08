"""What every compiled module of visp_active gets as it loads (finish_module), one mechanism per
kind of misuse a Python caller could make of a C++ object:

- **threads**: CaseSimulation.run() and run_steps() release the GIL while they run, and take the
  simulation, its log, servo (with its observer, switching and criterion), sensor, robot and
  recorder for their thread (visp_active::ExclusiveUse); so do SequenceReplay's, with its log,
  servo and tracker. Every method and property of those classes (GUARDED)
  takes its object the same way for the whole call: a call from another thread while a run
  holds it raises RuntimeError instead of reading or writing what the run is changing, and a run
  started while a call holds it refuses to start. The other classes hold the GIL for the whole
  of every call: the interpreter serialises them, and they are safe to share between threads.
- **construction** (in C++, python/src/casters.h): ``Cls.__new__(Cls)`` makes an object whose C++
  part was never constructed; the casters of every visp-active type refuse it with TypeError
  wherever it is passed to C++, as ``self`` of a method or property or as an argument.
- **enum values**: an enum made from an integer it does not name (``Case(7)``) is refused with
  ValueError, so no C++ function ever sees one.
- **pickled state**: ``__setstate__`` on an object that exists already (which pybind11 ignores,
  dropping the state) raises TypeError.
"""
from __future__ import annotations

import functools
import sys

GUARDED = ("CaseSimulation", "CaseLog", "ActiveServo", "Observer", "SwitchingPhases", "ActivationCriterion",
           "TwistProjection", "OrbitExcitation", "FeatureSensor", "GeometricSensor", "ImageSensor", "Robot",
           "FreeCamera", "ArmRobot", "Viper850Robot", "Afma6Robot", "SequenceRecorder", "SequenceReplay", "ReplayLog",
           "TagTracker")

# Not wrapped: what makes, pickles or describes an object without touching its C++ part.
_UNWRAPPED = {"_address", "__init__", "__new__", "__getstate__", "__setstate__", "__doc__", "__module__", "__dict__",
              "__weakref__", "__class__", "__getattribute__", "__setattr__", "__delattr__", "__dir__",
              "__init_subclass__", "__subclasshook__", "__reduce__", "__reduce_ex__", "__sizeof__"}


def _core():
    return sys.modules["visp_active._core"]  # loaded: every module imports it before finishing


def _taking(function):
    @functools.wraps(function)
    def guarded(self, *args, **kwargs):
        # The object is taken for this thread for the whole call (ExclusiveUse, re-entrant), not
        # checked then called: a run another thread starts in between is refused, not raced.
        with _core()._Use(self):
            return function(self, *args, **kwargs)

    return guarded


def _wrap_class(cls, wrap) -> None:
    """Wraps the methods and properties ``cls`` itself defines (those it inherits are wrapped on
    the class that defines them)."""
    for name, attr in list(vars(cls).items()):
        if name in _UNWRAPPED or name.startswith("__pybind11"):
            continue
        if type(attr).__name__ == "pybind11_static_property":  # a class constant: no object involved
            continue
        if isinstance(attr, property):
            setattr(cls, name, property(wrap(attr.fget) if attr.fget else None,
                                        wrap(attr.fset) if attr.fset else None, None, attr.__doc__))
        elif callable(attr) and not isinstance(attr, (staticmethod, classmethod, type)):
            setattr(cls, name, wrap(attr))


def _strict_enum(cls) -> None:
    named = {int(v) for v in cls.__members__.values()}
    original = cls.__init__

    @functools.wraps(original)
    def __init__(self, value, *args, **kwargs):
        if isinstance(value, int) and not isinstance(value, bool) and int(value) not in named:
            raise ValueError(f"{cls.__name__}: {value} is not one of its values "
                             f"({', '.join(f'{n} = {int(v)}' for n, v in cls.__members__.items())})")
        original(self, value, *args, **kwargs)

    cls.__init__ = __init__
    setstate = cls.__setstate__

    def __setstate__(self, state):
        if int(state) not in named:
            raise ValueError(f"{cls.__name__}: {state} is not one of its values")
        setstate(self, state)

    cls.__setstate__ = __setstate__


def _unpickling_only(cls) -> None:
    """__setstate__ makes an object from a pickled state; pybind11 ignores it (returns None) on an
    object already constructed, so that a state given there would be dropped without a word."""
    original = cls.__setstate__

    @functools.wraps(original)
    def __setstate__(self, *state):
        try:
            _core()._require_constructed(self)
        except TypeError:  # not constructed yet: pickle's own call, the one use
            return original(self, *state)
        raise TypeError(f"{cls.__name__}.__setstate__ makes an object while unpickling; this one exists already: "
                        f"set its attributes instead")

    cls.__setstate__ = __setstate__


def finish_module(module) -> None:
    """Called by each compiled module as it loads: guards every class ``module`` defines."""
    for cls in list(vars(module).values()):
        if not isinstance(cls, type) or cls.__module__ != module.__name__:
            continue
        classes = [cls] + [c for c in vars(cls).values() if isinstance(c, type) and c.__module__ == module.__name__]
        for c in classes:  # and the enums inside classes (ActivationCriterion.Mode)
            if hasattr(c, "__members__"):  # a pybind11 enum
                _strict_enum(c)
        if "__setstate__" in vars(cls) and not hasattr(cls, "__members__"):
            _unpickling_only(cls)
        if cls.__name__ in GUARDED:
            _wrap_class(cls, _taking)
