/*!
  \file LimitsColumns.h
  \brief limits.csv's columns (internal to the recording module), named in one place for
  SequenceRecorder::limits, which writes them, and Sequence::load, which reads them.
*/
#pragma once

#include <string>
#include <vector>

namespace visp_active
{
/*! The columns of a robot's m rates and p margins (MotionLimits), by group in the file's order: the
    rows of A (rate<j>_vx ... rate<j>_wz), b (bound<j>), the rows of G (margin<j>_vx ...), m
    (margin<j>) and beta (band<j>). */
struct LimitsColumns {
  std::vector<std::string> rates, bounds, marginRates, margins, bands;

  LimitsColumns(unsigned int m, unsigned int p)
  {
    static const char *const twist[6] = {"vx", "vy", "vz", "wx", "wy", "wz"};
    for (unsigned int j = 0; j < m; ++j) {
      for (const char *c : twist)
        rates.push_back("rate" + std::to_string(j) + "_" + c);
      bounds.push_back("bound" + std::to_string(j));
    }
    for (unsigned int j = 0; j < p; ++j) {
      for (const char *c : twist)
        marginRates.push_back("margin" + std::to_string(j) + "_" + c);
      margins.push_back("margin" + std::to_string(j));
      bands.push_back("band" + std::to_string(j));
    }
  }

  /*! The columns of a header: as many rates and margins as it names bound0, bound1, ... and band0,
      band1, ... */
  static LimitsColumns of(const std::vector<std::string> &header)
  {
    unsigned int m = 0, p = 0;
    for (const std::string &name : header) {
      m += name == "bound" + std::to_string(m);
      p += name == "band" + std::to_string(p);
    }
    return LimitsColumns(m, p);
  }

  /*! "stamp", then every column, in the file's order. */
  std::vector<std::string> all() const
  {
    std::vector<std::string> names = {"stamp"};
    for (const auto *group : {&rates, &bounds, &marginRates, &margins, &bands})
      names.insert(names.end(), group->begin(), group->end());
    return names;
  }
};
} // namespace visp_active
