#include <visp_active/vision/TagScene.h>
#include <visp_active/internal/Checks.h>
#include <visp_active/internal/TargetPoints.h>
#include <visp_active/core/SecondOrderIbvs.h>
#include <visp_active/vision/TagDetector.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <visp3/core/vpException.h>
#include <visp3/core/vpImageFilter.h>
#include <visp3/io/vpImageIo.h>

namespace visp_active
{
namespace
{
/*! Half-width of the blur kernel: +-3 sigma, in whole pixels (double: no overflow for absurd sigmas). */
double blurHalfWidth(double sigma) { return std::ceil(3 * sigma); }

/*! Narrows [lo, hi] to the u where a u + b >= 0. */
void keepNonNegative(double a, double b, double &lo, double &hi)
{
  if (a > 0)
    lo = std::max(lo, -b / a);
  else if (a < 0)
    hi = std::min(hi, -b / a);
  else if (b < 0)
    hi = -std::numeric_limits<double>::infinity();
}
} // namespace

void ImageFaults::validate() const
{
  if (!(noiseSigma >= 0) || !std::isfinite(noiseSigma))
    throw std::invalid_argument("faults.noise_sigma must be >= 0, got " + formatNumber(noiseSigma));
  if (!(blurSigma >= 0) || !std::isfinite(blurSigma))
    throw std::invalid_argument("faults.blur_sigma must be >= 0, got " + formatNumber(blurSigma));
  // below this a kernel's side taps weigh under e^-200 and the Gaussian of ViSP underflows to 0/0
  if (blurSigma > 0 && blurSigma < kMinBlurSigma)
    throw std::invalid_argument("faults.blur_sigma must be 0 (none) or at least " + formatNumber(kMinBlurSigma) +
                                " pixels (a smaller blur changes no pixel), got " + formatNumber(blurSigma));
}

void ImageFaults::validate(const CameraSettings &camera) const
{
  validate();
  const unsigned int side = std::min(camera.width, camera.height);
  if (2 * blurHalfWidth(blurSigma) > side) {
    std::ostringstream msg;
    msg << "faults.blur_sigma = " << blurSigma << " needs a " << 2 * blurHalfWidth(blurSigma) + 1
        << "-pixel Gaussian kernel (2 ceil(3 sigma) + 1), more than the image's " << side
        << "-pixel side (camera.width, camera.height) plus one: at most " << (side / 2) / 3.0 << " for this camera";
    throw std::invalid_argument(msg.str());
  }
}

TagScene::TagScene(const std::string &texturePath, double tagSize, const CameraSettings &camera,
                   const ImageFaults &faults)
  : m_camera(camera), m_faults(faults), m_tagSize(tagSize), m_rng(faults.seed)
{
  camera.validate();
  faults.validate(camera);
  requirePositive(tagSize, "target.tag_size");
  if (!std::ifstream(texturePath).good())
    throw std::runtime_error("TagScene: cannot read the tag texture '" + texturePath + "'");
  try {
    vpImageIo::read(m_texture, texturePath);
  } catch (const vpException &e) { // ViSP's message ("PNG read error") does not name the file
    throw std::runtime_error("TagScene: cannot read the tag texture '" + texturePath + "': " + e.getStringMessage());
  }
  if (m_texture.getWidth() < 2 || m_texture.getHeight() < 2)
    throw std::runtime_error("TagScene: the tag texture '" + texturePath + "' must be at least 2 x 2 pixels");
}

vpMatrix TagScene::tagCorners() const { return squareCorners(m_tagSize); }

void TagScene::render(const vpHomogeneousMatrix &cMo, vpImage<unsigned char> &I)
{
  I.resize(m_camera.height, m_camera.width); // no reallocation at the same size
  std::fill(I.bitmap, I.bitmap + I.getSize(), kBackground);
  warpTexture(cMo, I);
  applyFaults(I);
}

void TagScene::warpTexture(const vpHomogeneousMatrix &cMo, vpImage<unsigned char> &I) const
{
  // r3 . t: positive when the camera faces the textured side (vpImageSimulator's visibility test);
  // the back side and the plane seen edge-on show nothing. det G below is px py sx sy (r3 . t).
  const double planeDistance = cMo[0][2] * cMo[0][3] + cMo[1][2] * cMo[1][3] + cMo[2][2] * cMo[2][3];
  if (!(planeDistance > 0))
    return;
  const unsigned int W = m_texture.getWidth(), H = m_texture.getHeight();
  const double side = m_tagSize * kTextureCells / kTagCells, sx = side / W, sy = side / H;
  // Texel (k, l) is the plane point (X, Y) = (sx l + cx, sy k + cy): its centre, half a texel in.
  const double cx = 0.5 * (sx - side), cy = 0.5 * (sy - side);
  // G = K [r1 r2 t] A maps texel (l, k, 1) to z (u, v, 1), z the depth of the plane point.
  double B[3][3];
  for (unsigned int r = 0; r < 3; ++r) {
    B[r][0] = cMo[r][0] * sx;
    B[r][1] = cMo[r][1] * sy;
    B[r][2] = cMo[r][0] * cx + cMo[r][1] * cy + cMo[r][3];
  }
  const CameraSettings &c = m_camera;
  double G[3][3];
  for (unsigned int j = 0; j < 3; ++j) {
    G[0][j] = c.px * B[0][j] + c.u0 * B[2][j];
    G[1][j] = c.py * B[1][j] + c.v0 * B[2][j];
    G[2][j] = B[2][j];
  }
  // M = G^-1 maps pixel (u, v, 1) to (l, k, 1) / z; its last component is positive in front of the camera.
  double M[3][3];
  for (unsigned int i = 0; i < 3; ++i)
    for (unsigned int j = 0; j < 3; ++j) {
      const unsigned int j1 = (j + 1) % 3, j2 = (j + 2) % 3, i1 = (i + 1) % 3, i2 = (i + 2) % 3;
      M[i][j] = G[j1][i1] * G[j2][i2] - G[j1][i2] * G[j2][i1]; // adjugate: cofactor (j, i)
    }
  const double det = G[0][0] * M[0][0] + G[0][1] * M[1][0] + G[0][2] * M[2][0];
  for (auto &row : M)
    for (double &m : row)
      m /= det;

  const double lMax = W - 1, kMax = H - 1;
  const unsigned char *texture = m_texture.bitmap;
  for (unsigned int v = 0; v < I.getHeight(); ++v) {
    // Along the row, (X, Y, Z) = a u + b; the texture is seen where 0 <= X <= lMax Z, 0 <= Y <= kMax Z
    // (which implies Z >= 0: the plane point is in front), Z > 0 kept for the division.
    const double bX = M[0][1] * v + M[0][2], bY = M[1][1] * v + M[1][2], bZ = M[2][1] * v + M[2][2];
    double lo = 0, hi = I.getWidth() - 1;
    keepNonNegative(M[0][0], bX, lo, hi);
    keepNonNegative(lMax * M[2][0] - M[0][0], lMax * bZ - bX, lo, hi);
    keepNonNegative(M[1][0], bY, lo, hi);
    keepNonNegative(kMax * M[2][0] - M[1][0], kMax * bZ - bY, lo, hi);
    if (!(lo <= hi))
      continue;
    unsigned char *out = I[v];
    for (unsigned int u = static_cast<unsigned int>(std::ceil(lo)); u <= static_cast<unsigned int>(hi); ++u) {
      const double Z = M[2][0] * u + bZ;
      if (!(Z > 0))
        continue;
      const double r = 1 / Z;
      // clamped (min, max: no branches): rounding may put the span's end pixels a hair outside
      const double l = std::min(std::max((M[0][0] * u + bX) * r, 0.0), lMax),
                   k = std::min(std::max((M[1][0] * u + bY) * r, 0.0), kMax);
      const unsigned int l0 = std::min(static_cast<unsigned int>(l), W - 2),
                         k0 = std::min(static_cast<unsigned int>(k), H - 2);
      const double fl = l - l0, fk = k - k0;
      const unsigned char *p = texture + k0 * W + l0;
      const double top = p[0] + fl * (p[1] - p[0]), bottom = p[W] + fl * (p[W + 1] - p[W]);
      out[u] = static_cast<unsigned char>(top + fk * (bottom - top) + 0.5);
    }
  }
}

void TagScene::applyFaults(vpImage<unsigned char> &I)
{
  if (m_faults.blurSigma > 0) {
    vpImage<double> blurred;
    const unsigned int size = 2 * static_cast<unsigned int>(blurHalfWidth(m_faults.blurSigma)) + 1;
    vpImageFilter::gaussianBlur(I, blurred, size, m_faults.blurSigma);
    for (unsigned int i = 0; i < I.getSize(); ++i)
      I.bitmap[i] = static_cast<unsigned char>(std::clamp(std::lround(blurred.bitmap[i]), 0L, 255L));
  }
  if (m_faults.noiseSigma > 0) {
    std::normal_distribution<double> noise(0, m_faults.noiseSigma);
    for (unsigned int i = 0; i < I.getSize(); ++i)
      I.bitmap[i] = static_cast<unsigned char>(std::clamp(std::lround(I.bitmap[i] + noise(m_rng)), 0L, 255L));
  }
}
} // namespace visp_active
