#include "ImageHeader.h"

#include <algorithm>
#include <cctype>

namespace visp_active
{
namespace
{
unsigned int bigEndian(const unsigned char *b) { return (b[0] << 24) | (b[1] << 16) | (b[2] << 8) | b[3]; }
} // namespace

ImageFormat readImageHeader(std::istream &in, unsigned int &width, unsigned int &height, unsigned long &pgmMaxValue)
{
  unsigned char head[24] = {};
  in.read(reinterpret_cast<char *>(head), 2);
  if (in.gcount() == 2 && head[0] == 'P' && (head[1] == '5' || head[1] == '2')) {
    unsigned long values[3]; // width, height, maxval
    for (unsigned long &value : values) { // whitespace and # comments, then the number
      int c = in.get();
      while (c != EOF && (std::isspace(c) || c == '#')) {
        if (c == '#')
          while (c != EOF && c != '\n')
            c = in.get();
        c = in.get();
      }
      if (c == EOF || !std::isdigit(c))
        return ImageFormat::None;
      value = 0;
      for (; c != EOF && std::isdigit(c) && value < 1000000; c = in.get())
        value = 10 * value + static_cast<unsigned long>(c - '0');
    }
    width = static_cast<unsigned int>(values[0]);
    height = static_cast<unsigned int>(values[1]);
    pgmMaxValue = values[2];
    return ImageFormat::Pgm;
  }
  in.read(reinterpret_cast<char *>(head) + 2, 22);
  static const unsigned char png[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (in.gcount() != 22 || !std::equal(png, png + 8, head) || !std::equal(head + 12, head + 16, "IHDR"))
    return ImageFormat::None;
  width = bigEndian(head + 16);
  height = bigEndian(head + 20);
  return ImageFormat::Png;
}
} // namespace visp_active
