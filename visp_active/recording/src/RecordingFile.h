/*!
  \file RecordingFile.h
  \brief The one way a recording's text files are read (internal to the recording module).
*/
#pragma once

#include <visp_active/internal/NewFile.h>

#include <cstddef>
#include <stdexcept>
#include <string>

#include "ImageHeader.h"

namespace visp_active
{
/*!
  \class RecordingFileHandle
  \brief The one way a file of a recording is opened for reading: \p name, a path inside \p folder
  ("twists.csv", "images/000001.png"), opened component by component from the folder without
  following a symbolic link (the folder's own name included: a recording reads nothing outside it),
  without blocking (a pipe or a device is refused, never waited on), and checked on the descriptor
  opened: a regular file of at most \p maxBytes. Throws std::invalid_argument "FOLDER/NAME: what is
  wrong" (no such file, a symbolic link, a folder, not a regular file, too large, not readable).
*/
class RecordingFileHandle
{
public:
  RecordingFileHandle(const std::string &folder, const std::string &name, std::size_t maxBytes, const char *kind);
  ~RecordingFileHandle();
  RecordingFileHandle(RecordingFileHandle &&other) noexcept;
  RecordingFileHandle(const RecordingFileHandle &) = delete;
  RecordingFileHandle &operator=(const RecordingFileHandle &) = delete;
  RecordingFileHandle &operator=(RecordingFileHandle &&) = delete;
  /*! FOLDER/NAME, as messages name it. */
  const std::string &path() const { return m_path; }
  /*! Its size when opened (bytes). */
  std::size_t size() const { return m_size; }
  /*! Up to \p n bytes from its start (an image's header), without moving on. */
  std::string head(std::size_t n) const;
  /*! All of it (a file that shrinks while read ends where it ends). */
  std::string read() const;
  /*! The opened file itself as a path (/proc/self/fd/N), for a reader that takes a name: it reads
      what was checked, whatever has replaced the name since. */
  std::string openedPath() const;

private:
  int m_fd;
  std::size_t m_size;
  std::string m_path;
};

/*! True when \p name exists inside \p folder, a symbolic link included (which opening then
    refuses): an optional file of a recording is there or not. */
bool existsInRecording(const std::string &folder, const std::string &name);

/*!
  The text of \p name inside \p folder (RecordingFileHandle), a \p kind file ("TOML", "CSV"), at
  most \p maxBytes long, its UTF-8 byte-order mark dropped. Throws std::invalid_argument
  "FOLDER/NAME: what is wrong": RecordingFileHandle's refusals, not UTF-8 text, a NUL byte; so a
  bad input is named, whatever it is.
*/
std::string readRecordingFile(const std::string &folder, const std::string &name, std::size_t maxBytes,
                              const char *kind);

/*! \p value as a message shows text: in single quotes, cut to 60 characters with "...". */
std::string singleQuoted(const std::string &value);

/*! The character of the UTF-8 \p text at byte \p i, whole (all its bytes), for a message to show:
    a message is UTF-8 text, as a Python caller reads it. */
std::string characterAt(const std::string &text, std::size_t i);

/*! \p text cut to 60 bytes, on a character's boundary ("..." at the end): a message stays one short line. */
std::string shortened(const std::string &text);

/*! The file a recorder writes last, once every other file is whole: a recording without it is
    partial (killed, or never closed) and is refused. It holds the row counts of the tables. */
constexpr const char *kCompleteFile = "complete.toml";

/*! Removes a folder that recordingTargetProblem() finds to be a recording of ours, or a
    recorder's staging folder, file by file: only a recording's own files and images, and the
    folders once empty; nothing else is ever deleted. */
void removeRecording(const std::string &folder);

/*! Why \p folder cannot be written as a recording: "" when it does not exist, or when it is a
    folder (not a link) holding a complete recording of ours and nothing else (sequence.toml, the
    tables, complete.toml, images/NNNNNN.png|pgm), which a new recording may replace. */
std::string recordingTargetProblem(const std::string &folder);

/*! A new, empty folder beside \p folder (".NAME.rec-XXXXXX", mode 0700: nobody else can plant a
    link in it) where a recording is written before it is published. Throws std::system_error. */
std::string makeStagingFolder(const std::string &folder);

/*! Puts the complete recording \p staging at \p folder in one rename: exchanged with the complete
    recording there (then removed) or renamed onto an absent name; a name that has meanwhile
    become something else is refused (std::invalid_argument) and \p staging kept. Throws
    std::system_error when a rename fails. */
void publishRecording(const std::string &staging, const std::string &folder);

/*! The largest image file of a recording: a frame of CameraSettings::kMaxPixels (64 Mpx) as PGM, four times over. */
constexpr std::size_t kMaxImageBytes = std::size_t(256) << 20;
/*! The bytes of an image file read for its header (a PGM's comments included). */
constexpr std::size_t kImageHeaderBytes = 4096;

struct Sequence;
/*! Frame \p k's image of \p seq, opened (RecordingFileHandle) and its header checked: a PNG or a
    PGM of the camera's size (throws std::invalid_argument naming the file); its format in \p format. */
RecordingFileHandle openFrameImage(const Sequence &seq, unsigned int k, ImageFormat *format = nullptr);

/*! "image 'NAME': what is wrong" (or "image 'NAME' is 320x240 pixels, ...") from an error of
    openFrameImage() for frame \p k: the row's words, the file named once. */
std::string imageProblem(const Sequence &seq, unsigned int k, const std::invalid_argument &e);
} // namespace visp_active
