/*!
  \file ExclusiveUse.h
  \brief Objects one thread at a time: a second thread that tries gets an error, not a data race.
*/
#pragma once

#include <initializer_list>
#include <thread>

namespace visp_active
{
/*!
  \class ExclusiveUse
  \brief Marks a set of objects as in use by the calling thread for its lifetime (RAII). While
  they are, constructing another ExclusiveUse over any of them from another thread throws
  std::runtime_error naming \p what, and inUse() is true for them; the same thread may nest.

  The library's classes are not thread-safe, as ViSP's are not: one thread at a time per object.
  CaseSimulation::run() takes the simulation, its servo, sensor and robot with it, so two runs
  sharing a sensor refuse each other; the Python bindings also make every call on an object in
  use from another thread raise RuntimeError. No allocation: a fixed table of kSlots objects.
*/
class ExclusiveUse
{
public:
  /*! Takes \p objects (nullptr entries are skipped) for this thread; throws std::runtime_error
      when another thread holds one of them, or when more than kSlots are held at once. */
  ExclusiveUse(std::initializer_list<const void *> objects, const char *what);
  ~ExclusiveUse();
  ExclusiveUse(const ExclusiveUse &) = delete;
  ExclusiveUse &operator=(const ExclusiveUse &) = delete;

  /*! True while a thread other than the caller holds \p object. */
  static bool inUseElsewhere(const void *object);

  /*! The most objects held at once, over all threads. */
  static constexpr unsigned int kSlots = 4096;

private:
  static constexpr unsigned int kMaxObjects = 16;
  const void *m_objects[kMaxObjects];
  unsigned int m_count = 0;
};
} // namespace visp_active
