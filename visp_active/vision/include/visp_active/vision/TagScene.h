/*!
  \file TagScene.h
  \brief The rendered scene of image mode: an AprilTag 36h11 texture on the target plane.
*/
#pragma once

#include <random>
#include <string>

#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpImage.h>
#include <visp3/core/vpMatrix.h>

#include <visp_active/core/CameraSettings.h>

namespace visp_active
{
/*! Image faults applied to each rendered frame; all off by default. */
struct ImageFaults {
  /*! The smallest blur taken (pixels): below it the kernel's side taps weigh under e^-200. */
  static constexpr double kMinBlurSigma = 0.05;
  double noiseSigma = 0;   //!< faults.noise_sigma: std of additive Gaussian noise (grey levels)
  double blurSigma = 0;    //!< faults.blur_sigma: std of a Gaussian blur (pixels)
  unsigned int seed = 1;   //!< faults.seed: seed of the noise and of the dropped frames
  /*! Throws std::invalid_argument naming the key. */
  void validate() const;
  /*! validate(), and refuses a blur whose kernel (2 ceil(3 blurSigma) + 1 pixels) exceeds the
      camera's image by more than one pixel: vpImageFilter's mirrored borders would read outside it. */
  void validate(const CameraSettings &camera) const;
};

/*!
  \class TagScene
  \brief The tag texture on the target plane z = 0 of the object frame, rendered as a homography warp.

  The texture (data/tag36h11_0.png, made by data/make_tag.py) is 12 x 12 cells: the tag's 8-cell
  black square inside a 2-cell white margin. The black square is \p tagSize wide, centred on the
  object origin with image rows along +y and columns along +x, so its corners are
  (-h, -h), (h, -h), (h, h), (-h, h), h = tagSize / 2: the paper's four points for tagSize = 0.10 m.
  The background is mid grey (kBackground).

  Pixel convention (ViSP's, held end to end): the centre of image pixel (i, j) is the point
  (u, v) = (j, i); likewise the centre of texel (k, l) is l + 1/2 texel widths from the texture's
  left edge, so the texture's W texels span exactly its width. Each image pixel takes the bilinear
  interpolation of the texture at the plane point its centre sees. This is vpImageSimulator's image
  up to interpolation, except that vpImageSimulator maps the centres of texels 0 and W - 1 onto the
  texture's edges, stretching it by W / (W - 1) (tests/cpp/test_tag_scene.cpp compares the two).
  Only the pixels whose centre sees the texture are computed, row by row, in one thread.
*/
class TagScene
{
public:
  /*! Cells of the texture across. */
  static constexpr double kTextureCells = 12, kTagCells = 8; //!< cells of the black square across
  /*! Grey level of the background. */
  static constexpr unsigned char kBackground = 128;

  /*! Loads the texture; throws std::runtime_error naming the file if it cannot be read or is
      smaller than 2 x 2 texels (bilinear interpolation), std::invalid_argument for bad settings. */
  TagScene(const std::string &texturePath, double tagSize, const CameraSettings &camera,
           const ImageFaults &faults = ImageFaults());

  /*! Renders the view from pose cMo into I (resized to the camera's image), faults applied. */
  void render(const vpHomogeneousMatrix &cMo, vpImage<unsigned char> &I);

  /*! Object-frame corners of the black square, in the scenario's point order (4 x 3). */
  vpMatrix tagCorners() const;

  /*! The camera settings the scene renders with. */
  const CameraSettings &camera() const { return m_camera; }
  /*! Width of the tag's black square (m). */
  double tagSize() const { return m_tagSize; }

private:
  /*! Writes the texture seen from cMo over the pixels that see it; the others are left as they are. */
  void warpTexture(const vpHomogeneousMatrix &cMo, vpImage<unsigned char> &I) const;
  /*! Blur, then noise, as set by the faults. */
  void applyFaults(vpImage<unsigned char> &I);

  CameraSettings m_camera;
  ImageFaults m_faults;
  double m_tagSize;
  vpImage<unsigned char> m_texture;
  std::mt19937 m_rng;
};
} // namespace visp_active
