// A fresh folder for the tests that write files (recordings), under the system's temporary folder.
#pragma once

#include <filesystem>
#include <string>

#include <unistd.h>

namespace visp_active_test
{
/*! TMPDIR/visp_active_<suite>_<pid>/<name>, removed if it was there and not made: its parent is. */
inline std::filesystem::path freshFolder(const std::string &suite, const std::string &name)
{
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("visp_active_" + suite + "_" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir.parent_path());
  return dir;
}
} // namespace visp_active_test
