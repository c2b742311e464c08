/*!
  \file RecordingFile.h
  \brief The one way a recording's text files are read (internal to the recording module).
*/
#pragma once

#include <cstddef>
#include <string>

namespace visp_active
{
/*!
  The text of the file at \p path, a \p kind file ("TOML", "CSV"), at most \p maxBytes long, its
  UTF-8 byte-order mark dropped. Opened without blocking (a pipe or a device is refused, never
  waited on) and checked as opened (fstat of the descriptor read). Throws std::invalid_argument
  "PATH: what is wrong": no such file, a folder, not a regular file, too large, not readable, not
  UTF-8 text, a NUL byte; so a bad input is named, whatever it is.
*/
std::string readRecordingFile(const std::string &path, std::size_t maxBytes, const char *kind);

/*! \p value as a message shows text: in single quotes, cut to 60 characters with "...". */
std::string singleQuoted(const std::string &value);

/*! The character of the UTF-8 \p text at byte \p i, whole (all its bytes), for a message to show:
    a message is UTF-8 text, as a Python caller reads it. */
std::string characterAt(const std::string &text, std::size_t i);

/*! \p text cut to 60 bytes, on a character's boundary ("..." at the end): a message stays one short line. */
std::string shortened(const std::string &text);
} // namespace visp_active
