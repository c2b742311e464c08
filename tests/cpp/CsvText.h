// The lines and cells of the CSV files the tests read back (recordings, replay.csv).
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace visp_active_test
{
/*! The lines of \p file, without their ends. */
inline std::vector<std::string> lines(const std::filesystem::path &file)
{
  std::ifstream in(file);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);)
    out.push_back(line);
  return out;
}

/*! The comma-separated cells of \p line. */
inline std::vector<std::string> cells(const std::string &line)
{
  std::vector<std::string> out;
  std::istringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');)
    out.push_back(cell);
  return out;
}

/*! The cells of \p line as numbers ("nan" reads as NaN). */
inline std::vector<double> numbers(const std::string &line)
{
  std::vector<double> out;
  for (const std::string &cell : cells(line))
    out.push_back(std::strtod(cell.c_str(), nullptr));
  return out;
}
} // namespace visp_active_test
