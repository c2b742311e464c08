/*!
  \file NewFile.h
  \brief The one writer of a recording's files, for the modules that write them (internal: built
  into the recording module, never installed).
*/
#pragma once

#include <string>

namespace visp_active
{
/*! Writes \p bytes as the new file \p path: created, never an existing file or a link replaced
    (O_EXCL, O_NOFOLLOW), every byte written and the file closed, or std::system_error (the errno of
    the call that failed, \p path its what_arg). */
void writeNewRecordingFile(const std::string &path, const std::string &bytes);
} // namespace visp_active
