/*!
  \file TargetPoints.h
  \brief The paper's target: the four corners of a square, in the target frame.
*/
#pragma once

#include <visp3/core/vpMatrix.h>

namespace visp_active
{
/*! The corners (-h,-h,0), (h,-h,0), (h,h,0), (-h,h,0), h = size / 2, of a square of side \p size
    (4 x 3, one point a row): the paper's target for size 0.10 m, the tag's black square in image
    mode. */
vpMatrix squareCorners(double size);

/*! The side of the square whose squareCorners() \p points are (to 1e-9 m), 0 when they are not. */
double squareSide(const vpMatrix &points);
} // namespace visp_active
