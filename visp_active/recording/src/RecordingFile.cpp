#include "RecordingFile.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <system_error>
#include <utility>

#include <cstdio>
#include <cstdlib>
#include <vector>

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace visp_active
{
namespace
{
// The length of the UTF-8 sequence starting at text[i] (1 to 4), 0 when it is not one: overlong
// forms, surrogates and code points beyond U+10FFFF are not UTF-8.
std::size_t utf8Length(const std::string &text, std::size_t i)
{
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char b = byte(i);
  if (b < 0x80)
    return 1;
  std::size_t n = b >= 0xf0 ? 4 : b >= 0xe0 ? 3 : b >= 0xc2 ? 2 : 0;
  if (n == 0 || b > 0xf4 || i + n > text.size())
    return 0;
  for (std::size_t k = 1; k < n; ++k)
    if ((byte(i + k) & 0xc0) != 0x80)
      return 0;
  const unsigned char c = byte(i + 1);
  if ((b == 0xe0 && c < 0xa0) || (b == 0xed && c >= 0xa0) || (b == 0xf0 && c < 0x90) || (b == 0xf4 && c >= 0x90))
    return 0;
  return n;
}

// Where text stops being UTF-8, or npos.
std::size_t firstInvalidByte(const std::string &text)
{
  for (std::size_t i = 0; i < text.size();) {
    if (static_cast<unsigned char>(text[i]) < 0x80) { // ASCII, the bulk of a recording
      ++i;
      continue;
    }
    const std::size_t n = utf8Length(text, i);
    if (n == 0)
      return i;
    i += n;
  }
  return std::string::npos;
}

class Descriptor // closes what it holds
{
public:
  explicit Descriptor(int fd) : m_fd(fd) {}
  ~Descriptor()
  {
    if (m_fd >= 0)
      ::close(m_fd);
  }
  Descriptor(const Descriptor &) = delete;
  Descriptor &operator=(const Descriptor &) = delete;
  int get() const { return m_fd; }
  int release() { return std::exchange(m_fd, -1); } // the caller closes it
  friend void swap(Descriptor &a, Descriptor &b) noexcept { std::swap(a.m_fd, b.m_fd); }

private:
  int m_fd;
};
} // namespace

std::string shortened(const std::string &text)
{
  if (text.size() <= 60)
    return text;
  std::size_t cut = 57;
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xc0) == 0x80) // not inside a character
    --cut;
  return text.substr(0, cut) + "...";
}

std::string characterAt(const std::string &text, std::size_t i)
{
  const std::size_t n = i < text.size() ? utf8Length(text, i) : 0;
  return n ? text.substr(i, n) : std::string("?");
}

std::string singleQuoted(const std::string &value) { return shortened("'" + value + "'"); }

namespace
{
[[noreturn]] void refuseOpen(const std::string &path, int error, const char *kind)
{
  std::string what;
  struct stat st;
  if ((error == ENOTDIR || error == ELOOP) && ::lstat(path.c_str(), &st) == 0 && S_ISLNK(st.st_mode))
    error = ELOOP; // O_NOFOLLOW | O_DIRECTORY on a link says ENOTDIR: a link all the same
  if (error == ELOOP)
    what = "a symbolic link: a recording is read from its own folder, never through a link";
  else if (error == ENOENT)
    what = "no such file";
  else if (error == ENOTDIR)
    what = "not inside a folder (a component of the path is a file)";
  else if (error == EACCES || error == EPERM)
    what = "not readable (permission denied)";
  else if (error == EISDIR)
    what = std::string("is a folder, not a ") + kind + " file";
  else
    what = std::string("cannot be read: ") + std::strerror(error);
  throw std::invalid_argument(path + ": " + what);
}
} // namespace

RecordingFileHandle::RecordingFileHandle(const std::string &folder, const std::string &name, std::size_t maxBytes,
                                         const char *kind)
  : m_fd(-1), m_size(0), m_path(folder.empty() ? name : folder + "/" + name)
{
  // the folder, then each component below it, never through a link; O_NONBLOCK: a pipe is not waited on
  const std::string top = folder.empty() ? "." : folder;
  Descriptor dir(::open(top.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC));
  if (dir.get() < 0) {
    struct stat st;
    const int error = errno;
    if (error == ENOENT || (error == ENOTDIR && !(::lstat(top.c_str(), &st) == 0 && S_ISLNK(st.st_mode))))
      throw std::invalid_argument(top + ": " + (error == ENOENT ? "no such folder" : "not a folder"));
    refuseOpen(top, error, kind);
  }
  std::size_t from = 0;
  std::string walked = top;
  for (std::size_t slash = name.find('/'); slash != std::string::npos; slash = name.find('/', from)) {
    const std::string part = name.substr(from, slash - from);
    walked += "/" + part;
    from = slash + 1;
    if (part.empty() || part == ".")
      continue;
    Descriptor next(::openat(dir.get(), part.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC));
    if (next.get() < 0)
      refuseOpen(walked, errno, kind);
    swap(dir, next);
  }
  m_fd = ::openat(dir.get(), name.substr(from).c_str(), O_RDONLY | O_NONBLOCK | O_NOFOLLOW | O_CLOEXEC);
  if (m_fd < 0)
    refuseOpen(m_path, errno, kind);
  const auto refuse = [&](const std::string &what) {
    ::close(m_fd);
    throw std::invalid_argument(m_path + ": " + what);
  };
  struct stat st;
  if (::fstat(m_fd, &st) != 0)
    refuse(std::string("cannot be read: ") + std::strerror(errno));
  if (S_ISDIR(st.st_mode))
    refuse(std::string("is a folder, not a ") + kind + " file");
  if (!S_ISREG(st.st_mode))
    refuse("not a regular file (a device, a pipe or a socket)");
  if (static_cast<unsigned long long>(st.st_size) > maxBytes)
    refuse("larger than " + std::to_string(maxBytes >> 20) + " MB: not a recording's " + kind + " file");
  m_size = static_cast<std::size_t>(st.st_size);
}

RecordingFileHandle::~RecordingFileHandle()
{
  if (m_fd >= 0)
    ::close(m_fd);
}

RecordingFileHandle::RecordingFileHandle(RecordingFileHandle &&other) noexcept
  : m_fd(other.m_fd), m_size(other.m_size), m_path(std::move(other.m_path))
{
  other.m_fd = -1;
}

std::string RecordingFileHandle::head(std::size_t n) const
{
  std::string bytes(std::min(n, m_size), '\0');
  std::size_t got = 0;
  while (got < bytes.size()) {
    const ssize_t k = ::pread(m_fd, &bytes[got], bytes.size() - got, static_cast<off_t>(got));
    if (k < 0 && errno == EINTR)
      continue;
    if (k < 0)
      throw std::invalid_argument(m_path + ": cannot be read: " + std::strerror(errno));
    if (k == 0)
      break;
    got += static_cast<std::size_t>(k);
  }
  bytes.resize(got);
  return bytes;
}

std::string RecordingFileHandle::read() const { return head(m_size); }

std::string RecordingFileHandle::openedPath() const { return "/proc/self/fd/" + std::to_string(m_fd); }

void writeNewRecordingFile(const std::string &path, const std::string &bytes)
{
  Descriptor fd(::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666)); // the umask applies
  if (fd.get() < 0)
    throw std::system_error(errno, std::generic_category(), path);
  for (std::size_t done = 0; done < bytes.size();) {
    const ssize_t n = ::write(fd.get(), bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR)
      continue;
    if (n < 0)
      throw std::system_error(errno, std::generic_category(), path);
    done += static_cast<std::size_t>(n);
  }
  if (::close(fd.release()) != 0) // a write a file system defers may fail only here
    throw std::system_error(errno, std::generic_category(), path);
}

bool existsInRecording(const std::string &folder, const std::string &name)
{
  struct stat st;
  const std::string path = folder.empty() ? name : folder + "/" + name;
  return ::lstat(path.c_str(), &st) == 0;
}

std::string readRecordingFile(const std::string &folder, const std::string &name, std::size_t maxBytes,
                              const char *kind)
{
  const RecordingFileHandle file(folder, name, maxBytes, kind);
  std::string text = file.read();
  const auto refuse = [&](const std::string &what) { throw std::invalid_argument(file.path() + ": " + what); };
  if (text.compare(0, 3, "\xef\xbb\xbf") == 0) // a spreadsheet's or an editor's byte-order mark
    text.erase(0, 3);
  if (firstInvalidByte(text) != std::string::npos)
    refuse(std::string("not UTF-8 text: not a ") + kind + " file");
  const std::size_t nul = text.find('\0');
  if (nul != std::string::npos)
    refuse(std::string("not a ") + kind + " file: a NUL byte on line " +
           std::to_string(1 + std::count(text.begin(), text.begin() + static_cast<long>(nul), '\n')));
  return text;
}
namespace
{
const char *const kRecordingFiles[] = {"sequence.toml", "frames.csv", "twists.csv", "poses.csv", "limits.csv",
                                       kCompleteFile};

// images/NNNNNN.png or .pgm: SequenceRecorder::nextImageName()'s names
bool recorderImageName(const std::string &name)
{
  if (name.size() != 10 || (name.compare(6, 4, ".png") != 0 && name.compare(6, 4, ".pgm") != 0))
    return false;
  return std::all_of(name.begin(), name.begin() + 6, [](char c) { return c >= '0' && c <= '9'; });
}

// The entries of the folder open as \p fd (not . and ..), each with its lstat-like mode; the
// descriptor is the listing's (closed with it).
std::vector<std::pair<std::string, mode_t>> entries(int fd)
{
  std::vector<std::pair<std::string, mode_t>> list;
  DIR *dir = ::fdopendir(fd);
  if (!dir) {
    ::close(fd);
    return list;
  }
  while (const dirent *e = ::readdir(dir)) {
    const std::string name = e->d_name;
    if (name == "." || name == "..")
      continue;
    struct stat st;
    list.emplace_back(name, ::fstatat(::dirfd(dir), e->d_name, &st, AT_SYMLINK_NOFOLLOW) == 0 ? st.st_mode : 0);
  }
  ::closedir(dir);
  return list;
}

int openFolder(const std::string &path) { return ::open(path.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC); }

} // namespace

void removeRecording(const std::string &folder)
{
  const int images = openFolder(folder + "/images");
  if (images >= 0) {
    for (const auto &[name, mode] : entries(images))
      if (S_ISREG(mode) && recorderImageName(name))
        ::unlink((folder + "/images/" + name).c_str());
    ::rmdir((folder + "/images").c_str());
  }
  for (const char *name : kRecordingFiles)
    ::unlink((folder + "/" + name).c_str());
  ::rmdir(folder.c_str());
}

std::string recordingTargetProblem(const std::string &folder)
{
  struct stat st;
  if (::lstat(folder.c_str(), &st) != 0)
    return errno == ENOENT ? "" : std::string("cannot be examined: ") + std::strerror(errno);
  if (S_ISLNK(st.st_mode))
    return "a symbolic link: a recording is written in a folder of its own, never through a link";
  if (!S_ISDIR(st.st_mode))
    return "exists and is not a folder";
  const int fd = openFolder(folder);
  if (fd < 0)
    return std::string("cannot be listed: ") + std::strerror(errno);
  bool complete = false;
  const auto listed = entries(fd);
  for (const auto &[name, mode] : listed) {
    const bool known = std::any_of(std::begin(kRecordingFiles), std::end(kRecordingFiles),
                                   [&](const char *f) { return name == f; });
    if (known && S_ISREG(mode)) {
      complete = complete || name == kCompleteFile;
      continue;
    }
    if (name == "images" && S_ISDIR(mode)) {
      const int images = openFolder(folder + "/images");
      for (const auto &[image, imageMode] : images < 0 ? decltype(entries(0)){} : entries(images))
        if (!S_ISREG(imageMode) || !recorderImageName(image))
          return "holds images/" + shortened(image) + ", which no recorder wrote: only a complete recording is "
                 "replaced; remove it or record elsewhere";
      continue;
    }
    return "holds " + shortened(name) + ", which is not a recording's file: only a complete recording is "
           "replaced; remove it or record elsewhere";
  }
  return complete || listed.empty() ? "" : std::string("holds a partial recording (no ") + kCompleteFile +
                             "): only a complete recording is replaced; remove it or record elsewhere";
}

std::string makeStagingFolder(const std::string &folder)
{
  std::string path = folder;
  while (path.size() > 1 && path.back() == '/')
    path.pop_back();
  const std::size_t slash = path.rfind('/');
  const std::string parent = slash == std::string::npos ? "" : path.substr(0, slash + 1);
  const std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  std::string pattern = parent + "." + name + ".rec-XXXXXX";
  if (!::mkdtemp(&pattern[0]))
    throw std::system_error(errno, std::generic_category(), parent.empty() ? std::string(".") : parent);
  return pattern;
}

void publishRecording(const std::string &staging, const std::string &folder)
{
  const std::string problem = recordingTargetProblem(folder);
  if (!problem.empty())
    throw std::invalid_argument(folder + ": " + problem + " (the recording is kept in " + staging + ")");
  const mode_t mask = ::umask(0); // the folder as the other outputs are: the umask's mode, not mkdtemp's 0700
  ::umask(mask);
  ::chmod(staging.c_str(), 0777 & ~mask);
  if (::renameat2(AT_FDCWD, staging.c_str(), AT_FDCWD, folder.c_str(), RENAME_NOREPLACE) == 0)
    return;
  if (errno != EEXIST && errno != EINVAL && errno != ENOSYS)
    throw std::system_error(errno, std::generic_category(), folder);
  // a complete recording is there: exchanged in one step, else set aside first (a file system without exchange)
  if (::renameat2(AT_FDCWD, staging.c_str(), AT_FDCWD, folder.c_str(), RENAME_EXCHANGE) == 0) {
    removeRecording(staging);
    return;
  }
  const std::string old = makeStagingFolder(folder);
  if (::rename(folder.c_str(), (old + "/old").c_str()) != 0)
    throw std::system_error(errno, std::generic_category(), folder);
  if (::rename(staging.c_str(), folder.c_str()) != 0)
    throw std::system_error(errno, std::generic_category(), folder);
  removeRecording(old + "/old");
  ::rmdir(old.c_str());
}
} // namespace visp_active
