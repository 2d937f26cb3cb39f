/* src/lidar/laz/laz_median5.h: LASzip's StreamingMedian5, the median of the last five
 * values that the POINT10 v2 and POINT14 v3 models predict dx and dy from. Shared by
 * src/lidar/laz/laz_point10.c and src/lidar/laz/laz_point14.c. */
#ifndef IH_LIDAR_LAZ_MEDIAN5_H
#define IH_LIDAR_LAZ_MEDIAN5_H

#include <stdint.h>
#include <string.h>

typedef struct ih_median5 {
  int32_t v[5];
  int high;
} ih_median5;

/* The streaming median of the last five values (LASzip's StreamingMedian5): v[] is
 * kept sorted; `high` alternates which end a new value evicts. */
static inline void ih_median5_init(ih_median5 *m) {
  memset(m->v, 0, sizeof m->v);
  m->high = 1;
}

static inline void ih_median5_add(ih_median5 *m, int32_t x) {
  int32_t *v = m->v;
  if (m->high) {
    if (x < v[2]) {
      v[4] = v[3];
      v[3] = v[2];
      if (x < v[0]) {
        v[2] = v[1];
        v[1] = v[0];
        v[0] = x;
      } else if (x < v[1]) {
        v[2] = v[1];
        v[1] = x;
      } else {
        v[2] = x;
      }
    } else {
      if (x < v[3]) {
        v[4] = v[3];
        v[3] = x;
      } else {
        v[4] = x;
      }
      m->high = 0;
    }
  } else {
    if (v[2] < x) {
      v[0] = v[1];
      v[1] = v[2];
      if (v[4] < x) {
        v[2] = v[3];
        v[3] = v[4];
        v[4] = x;
      } else if (v[3] < x) {
        v[2] = v[3];
        v[3] = x;
      } else {
        v[2] = x;
      }
    } else {
      if (v[1] < x) {
        v[0] = v[1];
        v[1] = x;
      } else {
        v[0] = x;
      }
      m->high = 1;
    }
  }
}

#endif
