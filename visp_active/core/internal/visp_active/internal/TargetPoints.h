/*!
  \file TargetPoints.h
  \brief The paper's target: the four corners of a square, in the target frame.
*/
#pragma once

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpMatrix.h>

namespace visp_active
{
/*! The corners (-h,-h,0), (h,-h,0), (h,h,0), (-h,h,0), h = size / 2, of a square of side \p size
    (4 x 3, one point a row): the paper's target for size 0.10 m, the tag's black square in image
    mode. */
vpMatrix squareCorners(double size);

/*! The exact projection of \p points (N x 3, one a row, in the target frame) seen from pose \p cMo:
    s (2N, normalized x = X/Z, y = Y/Z) and chi = 1/Z (N). Returns -1, or the index of the first
    point not in front of the camera (Z <= 0), where it stops. Scenario::project and the desired
    pose of a recording (Sequence::load) both project so. */
int projectPoints(const vpMatrix &points, const vpHomogeneousMatrix &cMo, vpColVector &s, vpColVector &chi);

/*! The side of the square whose squareCorners() \p points are (to 1e-9 m), 0 when they are not. */
double squareSide(const vpMatrix &points);
} // namespace visp_active
