/* src/geo/wmm_internal.h: the pieces of the WMM evaluator (wmm.c) that the unit tests
 * check on their own. Not part of the public API. */
#ifndef IH_GEO_WMM_INTERNAL_H
#define IH_GEO_WMM_INTERNAL_H

#include "isohyp/wmm.h"

/* Index of (n, m) in the triangular arrays: n (n + 1) / 2 + m. */
#define IH_WMM_INDEX(n, m) ((n) * ((n) + 1) / 2 + (m))
#define IH_WMM_NCOEF IH_WMM_INDEX(IH_WMM_MAX_DEGREE + 1, 0)

/* Schmidt semi-normalised associated Legendre functions of sin(phi) for 0 <= m <= n <= nmax
 * at geocentric latitude phi (radians): p = P_n^m(sin phi), dp = dP_n^m(sin phi)/dphi and
 * pc = P_n^m(sin phi) / cos(phi) (0 for m = 0), all finite at the poles. Arrays of
 * IH_WMM_NCOEF entries, indexed by IH_WMM_INDEX. */
void ih__wmm_legendre(int nmax, double phi, double *p, double *dp, double *pc);

/* WGS84 geodetic (lat, height km) to geocentric spherical latitude (radians) and radius (km). */
void ih__wmm_geocentric(double lat_rad, double height_km, double *phi_c, double *r_km);

#endif
