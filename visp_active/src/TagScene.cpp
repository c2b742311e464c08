#include <visp_active/TagScene.h>
#include <visp_active/Scenario.h>
#include <visp_active/SecondOrderIbvs.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>

#include <visp3/core/vpImageFilter.h>
#include <visp3/io/vpImageIo.h>

namespace visp_active
{
void CameraSettings::validate() const
{
  if (width < 16 || height < 16)
    throw std::invalid_argument("camera.width and camera.height must be at least 16 pixels");
  requirePositive(px, "camera.px");
  requirePositive(py, "camera.py");
  if (!std::isfinite(u0) || !std::isfinite(v0))
    throw std::invalid_argument("camera.u0 and camera.v0 must be finite");
}

void ImageFaults::validate() const
{
  if (!(noiseSigma >= 0) || !std::isfinite(noiseSigma))
    throw std::invalid_argument("faults.noise_sigma must be >= 0, got " + std::to_string(noiseSigma));
  if (!(blurSigma >= 0) || !std::isfinite(blurSigma))
    throw std::invalid_argument("faults.blur_sigma must be >= 0, got " + std::to_string(blurSigma));
}

TagScene::TagScene(const std::string &texturePath, double tagSize, const CameraSettings &camera,
                   const ImageFaults &faults)
  : m_camera(camera), m_faults(faults), m_tagSize(tagSize), m_simulator(vpImageSimulator::GRAY_SCALED),
    m_rng(faults.seed)
{
  camera.validate();
  faults.validate();
  requirePositive(tagSize, "target.tag_size");
  if (!std::ifstream(texturePath).good())
    throw std::runtime_error("TagScene: cannot read the tag texture '" + texturePath + "'");
  vpImage<unsigned char> texture;
  vpImageIo::read(texture, texturePath);
  // the whole texture's corners, in the order vpImageSimulator takes them: image TL, TR, BR, BL
  const vpMatrix textureCorners = Scenario::squareCorners(tagSize * kTextureCells / kTagCells);
  vpColVector X[4];
  for (unsigned int k = 0; k < 4; ++k)
    X[k] = textureCorners.getRow(k).t();
  m_simulator.setInterpolationType(vpImageSimulator::BILINEAR_INTERPOLATION);
  m_simulator.setCleanPreviousImage(true, vpColor(128, 128, 128));
  m_simulator.init(texture, X);
}

vpMatrix TagScene::tagCorners() const { return Scenario::squareCorners(m_tagSize); }

void TagScene::render(const vpHomogeneousMatrix &cMo, vpImage<unsigned char> &I)
{
  I.resize(m_camera.height, m_camera.width);
  m_simulator.setCameraPosition(cMo);
  m_simulator.getImage(I, m_camera.parameters());
  if (m_faults.blurSigma > 0) {
    vpImage<double> blurred;
    const unsigned int size = 2 * static_cast<unsigned int>(std::ceil(3 * m_faults.blurSigma)) + 1;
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
