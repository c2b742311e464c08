#include "RecordingFile.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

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

std::string readRecordingFile(const std::string &path, std::size_t maxBytes, const char *kind)
{
  const auto refuse = [&](const std::string &what) { throw std::invalid_argument(path + ": " + what); };
  // O_NONBLOCK: opening a pipe does not wait for a writer; what was opened is what fstat checks
  const Descriptor fd(::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC));
  if (fd.get() < 0) {
    if (errno == ENOENT || errno == ENOTDIR)
      refuse("no such file");
    if (errno == EACCES || errno == EPERM)
      refuse("not readable (permission denied)");
    refuse(std::string("cannot be read: ") + std::strerror(errno));
  }
  struct stat st;
  if (::fstat(fd.get(), &st) != 0)
    refuse(std::string("cannot be read: ") + std::strerror(errno));
  if (S_ISDIR(st.st_mode))
    refuse(std::string("is a folder, not a ") + kind + " file");
  if (!S_ISREG(st.st_mode))
    refuse("not a regular file (a device, a pipe or a socket)");
  if (static_cast<unsigned long long>(st.st_size) > maxBytes)
    refuse("larger than " + std::to_string(maxBytes >> 20) + " MB: not a recording's " + kind + " file");
  std::string text(static_cast<std::size_t>(st.st_size), '\0');
  std::size_t got = 0;
  while (got < text.size()) { // a file that shrinks while read ends where it ends
    const ssize_t n = ::read(fd.get(), &text[got], text.size() - got);
    if (n < 0 && errno == EINTR)
      continue;
    if (n < 0)
      refuse(std::string("cannot be read: ") + std::strerror(errno));
    if (n == 0)
      break;
    got += static_cast<std::size_t>(n);
  }
  text.resize(got);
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
} // namespace visp_active
