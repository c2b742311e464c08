#include <visp_active/core/InteractionMatrix.h>
#include <visp_active/core/SfmModel.h>

#include <sstream>
#include <stdexcept>

namespace visp_active
{
namespace
{
void checkSameLayout(const vpColVector &s, const vpColVector &chi, const vpColVector *sDot, const vpColVector *chiDot)
{
  const unsigned int n = SfmModel::pointCount(s);
  if (chi.size() == n && (!sDot || sDot->size() == s.size()) && (!chiDot || chiDot->size() == n))
    return; // the stream below is built only on failure: it costs more than the products
  std::ostringstream msg;
  if (chi.size() != n)
    msg << "chi has " << chi.size() << " entries, s has " << n << " points";
  else if (sDot && sDot->size() != s.size())
    msg << "sDot has " << sDot->size() << " entries, s has " << s.size();
  else if (chiDot && chiDot->size() != n)
    msg << "chiDot has " << chiDot->size() << " entries, s has " << n << " points";
  throw std::invalid_argument("InteractionMatrix: " + msg.str());
}
} // namespace

vpMatrix InteractionMatrix::compute(const vpColVector &s, const vpColVector &chi)
{
  vpMatrix L;
  compute(s, chi, L);
  return L;
}

void InteractionMatrix::compute(const vpColVector &s, const vpColVector &chi, vpMatrix &L)
{
  checkSameLayout(s, chi, nullptr, nullptr);
  const unsigned int n = chi.size();
  L.resize(2 * n, 6, false);
  for (unsigned int i = 0; i < n; ++i) {
    const double x = s[2 * i], y = s[2 * i + 1], c = chi[i];
    double *lx = L[2 * i], *ly = L[2 * i + 1];
    lx[0] = -c;  lx[1] = 0;   lx[2] = x * c; lx[3] = x * y;   lx[4] = -(1 + x * x); lx[5] = y;
    ly[0] = 0;   ly[1] = -c;  ly[2] = y * c; ly[3] = 1 + y * y; ly[4] = -x * y;     ly[5] = -x;
  }
}

vpMatrix InteractionMatrix::derivative(const vpColVector &s, const vpColVector &chi, const vpColVector &sDot,
                                       const vpColVector &chiDot)
{
  vpMatrix Ld;
  derivative(s, chi, sDot, chiDot, Ld);
  return Ld;
}

void InteractionMatrix::derivative(const vpColVector &s, const vpColVector &chi, const vpColVector &sDot,
                                   const vpColVector &chiDot, vpMatrix &Ld)
{
  checkSameLayout(s, chi, &sDot, &chiDot);
  const unsigned int n = chi.size();
  Ld.resize(2 * n, 6, false);
  for (unsigned int i = 0; i < n; ++i) {
    const double x = s[2 * i], y = s[2 * i + 1], c = chi[i];
    const double xd = sDot[2 * i], yd = sDot[2 * i + 1], cd = chiDot[i];
    const double xyd = xd * y + x * yd;
    double *lx = Ld[2 * i], *ly = Ld[2 * i + 1];
    lx[0] = -cd; lx[1] = 0;   lx[2] = xd * c + x * cd; lx[3] = xyd;        lx[4] = -2 * x * xd; lx[5] = yd;
    ly[0] = 0;   ly[1] = -cd; ly[2] = yd * c + y * cd; ly[3] = 2 * y * yd; ly[4] = -xyd;        ly[5] = -xd;
  }
}
} // namespace visp_active
