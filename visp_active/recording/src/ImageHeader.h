/*!
  \file ImageHeader.h
  \brief What an image file of a recording is, from its header alone (internal to the recording module).
*/
#pragma once

#include <istream>

namespace visp_active
{
/*! The formats of a recording's images. */
enum class ImageFormat { None, Png, Pgm };

/*! The format, width and height in the PNG (IHDR chunk) or PGM (P2, P5) header at the start of
    \p in; ImageFormat::None when it is neither. A PGM's maxval goes to \p pgmMaxValue (left as it
    is for a PNG). Its pixels are not read. */
ImageFormat readImageHeader(std::istream &in, unsigned int &width, unsigned int &height,
                            unsigned long &pgmMaxValue);
} // namespace visp_active
