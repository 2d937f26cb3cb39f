/* src/base/ih_base.h: the small constants and byte readers the library shares, one name
 * each: π and degrees to radians (C11 has no M_PI), the metres of one degree of latitude
 * (the WGS 84 ellipsoid's mean, 111 320 m, used only to turn metre sizes into rough degree
 * sizes for geographic CRSs), the longest path isohyp composes (Linux's PATH_MAX), and
 * little-endian loads from unaligned memory (LAS 1.4, R15: every field is little-endian),
 * used by the LAS/LAZ/COPC readers and the GeoTIFF keys. Internal (src/), not public. */
#ifndef IH_BASE_H
#define IH_BASE_H

#include <stdint.h>
#include <string.h>

#define IH_PI 3.14159265358979323846
#define IH_DEG_TO_RAD (IH_PI / 180.0)
#define IH_METRES_PER_DEGREE 111320.0
#define IH_PATH_MAX 4096

static inline uint16_t ih_le16(const uint8_t *p) { return (uint16_t)(p[0] | (p[1] << 8)); }
static inline uint32_t ih_le32(const uint8_t *p) {
  return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}
static inline uint64_t ih_le64(const uint8_t *p) {
  return (uint64_t)ih_le32(p) | ((uint64_t)ih_le32(p + 4) << 32);
}
static inline double ih_led(const uint8_t *p) {
  uint64_t u = ih_le64(p);
  double d;
  memcpy(&d, &u, sizeof d);
  return d;
}

#endif
