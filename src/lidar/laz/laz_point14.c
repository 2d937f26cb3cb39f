/* src/lidar/laz/laz_point14.c: the POINT14 item of LASzip's layered compression (versions
 * 3 and 4): the 30-byte core of point formats 6–10 in 9 layers.
 *
 * Follows LASreadItemCompressed_POINT14_v3/_v4 of LASzip 3.4 (lasreaditemcompressed_
 * v3.cpp, laszip_common_v3.hpp; Isenburg 2013), written anew in C; bit-exactness with
 * LASzip is the point, so every context choice, model size and update order is
 * LASzip's:
 *   - 4 scanner-channel contexts, each with its own models and last point; a point
 *     whose channel differs switches context (a new context starts from the previous
 *     context's last point);
 *   - layer 0 (always decoded): a "changed values" symbol (context: first/last return
 *     and GPS change of the last point) saying whether scanner channel, point source,
 *     GPS time, scan angle, number of returns and return number changed; the returns;
 *     X and Y as corrections to a streaming median of 5 of the last differences (12
 *     medians by return map × GPS change), contexts from the other's bit count k;
 *   - Z predicted from the last Z of the same return level (8 levels);
 *   - classification (64 models by last class and single return), flags (64 models by
 *     last flags), intensity (8 last values by return type × GPS change), scan angle,
 *     user data (64 models by last user data / 4), point source: each in its layer;
 *   - GPS time: LASzip's multi-sequence predictor: 4 sequences of (last time, last
 *     integer difference); a symbol says "same difference × multi", "full new time",
 *     or "switch to sequence k".
 * Written here because no Debian package ships a LAZ decoder for C.
 */
#include <stdlib.h>
#include <string.h>

#include "base/ih_base.h"
#include "isohyp/las.h"
#include "lidar/laz/laz_layered_items.h"
#include "lidar/laz/laz_median5.h"

enum { L_XY, L_Z, L_CLASS, L_FLAGS, L_INTENSITY, L_SCAN, L_USER, L_SOURCE, L_GPS };

#define GPS_MULTI 500
#define GPS_MULTI_MINUS (-10)
#define GPS_MULTI_CODE_FULL (GPS_MULTI - GPS_MULTI_MINUS + 1) /* 511 */
#define GPS_MULTI_TOTAL (GPS_MULTI - GPS_MULTI_MINUS + 5)     /* 515 */
#define GPS_MAX_SWITCHES 3 /* a valid stream switches sequence at most once per point */

/* LASzip's number_return_map_6ctx and number_return_level_8ctx (laszip_common_v3.hpp):
 * the context of a (number of returns, return number) pair. */
static const uint8_t return_map_6ctx[16][16] = {
    {0, 1, 2, 3, 4, 5, 3, 4, 4, 5, 5, 5, 5, 5, 5, 5}, {1, 0, 1, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3},
    {2, 1, 2, 4, 4, 4, 4, 4, 4, 4, 4, 3, 3, 3, 3, 3}, {3, 3, 4, 5, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4},
    {4, 3, 4, 4, 5, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4}, {5, 3, 4, 4, 4, 5, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4},
    {3, 3, 4, 4, 4, 4, 5, 4, 4, 4, 4, 4, 4, 4, 4, 4}, {4, 3, 4, 4, 4, 4, 4, 5, 4, 4, 4, 4, 4, 4, 4, 4},
    {4, 3, 4, 4, 4, 4, 4, 4, 5, 4, 4, 4, 4, 4, 4, 4}, {5, 3, 4, 4, 4, 4, 4, 4, 4, 5, 4, 4, 4, 4, 4, 4},
    {5, 3, 4, 4, 4, 4, 4, 4, 4, 4, 5, 4, 4, 4, 4, 4}, {5, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5, 4, 4, 4},
    {5, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5, 5, 4, 4}, {5, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5, 5, 4},
    {5, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5, 5}, {5, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5}};

static const uint8_t return_level_8ctx[16][16] = {
    {0, 1, 2, 3, 4, 5, 6, 7, 7, 7, 7, 7, 7, 7, 7, 7}, {1, 0, 1, 2, 3, 4, 5, 6, 7, 7, 7, 7, 7, 7, 7, 7},
    {2, 1, 0, 1, 2, 3, 4, 5, 6, 7, 7, 7, 7, 7, 7, 7}, {3, 2, 1, 0, 1, 2, 3, 4, 5, 6, 7, 7, 7, 7, 7, 7},
    {4, 3, 2, 1, 0, 1, 2, 3, 4, 5, 6, 7, 7, 7, 7, 7}, {5, 4, 3, 2, 1, 0, 1, 2, 3, 4, 5, 6, 7, 7, 7, 7},
    {6, 5, 4, 3, 2, 1, 0, 1, 2, 3, 4, 5, 6, 7, 7, 7}, {7, 6, 5, 4, 3, 2, 1, 0, 1, 2, 3, 4, 5, 6, 7, 7},
    {7, 7, 6, 5, 4, 3, 2, 1, 0, 1, 2, 3, 4, 5, 6, 7}, {7, 7, 7, 6, 5, 4, 3, 2, 1, 0, 1, 2, 3, 4, 5, 6},
    {7, 7, 7, 7, 6, 5, 4, 3, 2, 1, 0, 1, 2, 3, 4, 5}, {7, 7, 7, 7, 7, 6, 5, 4, 3, 2, 1, 0, 1, 2, 3, 4},
    {7, 7, 7, 7, 7, 7, 6, 5, 4, 3, 2, 1, 0, 1, 2, 3}, {7, 7, 7, 7, 7, 7, 7, 6, 5, 4, 3, 2, 1, 0, 1, 2},
    {7, 7, 7, 7, 7, 7, 7, 7, 6, 5, 4, 3, 2, 1, 0, 1}, {7, 7, 7, 7, 7, 7, 7, 7, 7, 6, 5, 4, 3, 2, 1, 0}};

static const char *const layer_names[IH_LZ_P14_LAYERS] = {
    "channel/returns/XY", "Z", "classification", "flags", "intensity",
    "scan angle", "user data", "point source", "GPS time"};

const char *ih__lz_point14_layer_name(unsigned i) {
  return i < IH_LZ_P14_LAYERS ? layer_names[i] : "?";
}


/* The fields of a point, unpacked. */
typedef struct {
  int32_t X, Y, Z;
  uint16_t intensity;
  uint8_t r, n;                 /* return number, number of returns (4 bits each) */
  uint8_t class_flags, channel; /* 4 bits, 2 bits */
  uint8_t scan_dir, edge;       /* 1 bit each */
  uint8_t classification, user_data;
  int16_t scan_angle;
  uint16_t source;
  uint64_t gps; /* the double's bits */
  uint8_t gps_change;
} p14_point;

static void p14_unpack(const uint8_t *b, p14_point *p) {
  p->X = (int32_t)ih_le32(b);
  p->Y = (int32_t)ih_le32(b + 4);
  p->Z = (int32_t)ih_le32(b + 8);
  p->intensity = ih_le16(b + 12);
  p->r = b[14] & 15;
  p->n = b[14] >> 4;
  p->class_flags = b[15] & 15;
  p->channel = (b[15] >> 4) & 3;
  p->scan_dir = (b[15] >> 6) & 1;
  p->edge = b[15] >> 7;
  p->classification = b[16];
  p->user_data = b[17];
  p->scan_angle = (int16_t)ih_le16(b + 18);
  p->source = ih_le16(b + 20);
  p->gps = 0;
  for (int i = 7; i >= 0; i--) p->gps = p->gps << 8 | b[22 + i];
  p->gps_change = 0;
}

static inline void p14_pack(const p14_point *p, uint8_t *o) {
  ih_lz_st32(o, (uint32_t)p->X);
  ih_lz_st32(o + 4, (uint32_t)p->Y);
  ih_lz_st32(o + 8, (uint32_t)p->Z);
  ih_lz_st16(o + 12, p->intensity);
  o[14] = (uint8_t)(p->r | p->n << 4);
  o[15] = (uint8_t)(p->class_flags | p->channel << 4 | p->scan_dir << 6 | p->edge << 7);
  o[16] = p->classification;
  o[17] = p->user_data;
  ih_lz_st16(o + 18, (uint16_t)p->scan_angle);
  ih_lz_st16(o + 20, p->source);
  ih_lz_st64(o + 22, p->gps);
}

/* One scanner channel's models and last values. */
typedef struct {
  int used;         /* created in this chunk */
  unsigned alloc;   /* layer groups whose models exist (bit per layer) */
  p14_point last;
  uint16_t last_intensity[8];
  ih_median5 mx[12], my[12];
  int32_t last_z[8];
  /* channel/returns/XY */
  ih_arith_model changed[8], channel, rn_gps_same;
  ih_arith_model nor[16], rn[16];
  uint64_t nor_alloc, nor_valid, rn_alloc, rn_valid;
  ih_int_decompressor dx, dy;
  /* Z */
  ih_int_decompressor z;
  /* classification, flags, user data: created lazily */
  ih_arith_model cls[64], flg[64], user[64];
  uint64_t cls_alloc, cls_valid, flg_alloc, flg_valid, user_alloc, user_valid;
  ih_int_decompressor intensity, scan, source;
  /* GPS time */
  ih_arith_model gps_multi, gps_0diff;
  ih_int_decompressor gps;
  uint32_t g_last, g_next;
  uint64_t g_time[4];
  int32_t g_diff[4];
  int32_t g_counter[4];
} p14_ctx;

struct ih_lz_point14 {
  unsigned version;
  unsigned requested; /* layers wanted (bit per layer) */
  unsigned active;    /* requested and non-empty in this chunk */
  unsigned cur;       /* current context */
  int nomem, corrupt;
  ih_arith_decoder dec[IH_LZ_P14_LAYERS];
  ih_arith_model fb16, fb64, fb256; /* fallbacks, see ih_lz_lazy_model */
  p14_ctx ctx[4];
};

static void free_group(p14_ctx *c, unsigned layer) {
  switch (layer) {
    case L_XY:
      for (int i = 0; i < 8; i++) ih__arith_model_free(&c->changed[i]);
      ih__arith_model_free(&c->channel);
      ih__arith_model_free(&c->rn_gps_same);
      for (int i = 0; i < 16; i++) {
        ih__arith_model_free(&c->nor[i]);
        ih__arith_model_free(&c->rn[i]);
      }
      c->nor_alloc = c->nor_valid = c->rn_alloc = c->rn_valid = 0;
      ih__intdec_free(&c->dx);
      ih__intdec_free(&c->dy);
      break;
    case L_Z: ih__intdec_free(&c->z); break;
    case L_CLASS:
      for (int i = 0; i < 64; i++) ih__arith_model_free(&c->cls[i]);
      c->cls_alloc = c->cls_valid = 0;
      break;
    case L_FLAGS:
      for (int i = 0; i < 64; i++) ih__arith_model_free(&c->flg[i]);
      c->flg_alloc = c->flg_valid = 0;
      break;
    case L_INTENSITY: ih__intdec_free(&c->intensity); break;
    case L_SCAN: ih__intdec_free(&c->scan); break;
    case L_USER:
      for (int i = 0; i < 64; i++) ih__arith_model_free(&c->user[i]);
      c->user_alloc = c->user_valid = 0;
      break;
    case L_SOURCE: ih__intdec_free(&c->source); break;
    case L_GPS:
      ih__arith_model_free(&c->gps_multi);
      ih__arith_model_free(&c->gps_0diff);
      ih__intdec_free(&c->gps);
      break;
  }
}

/* Allocate a layer's fixed models (LASzip's createSymbolModel / IntegerCompressor). */
static int alloc_group(p14_ctx *c, unsigned layer) {
  int bad = 0;
  switch (layer) {
    case L_XY:
      for (int i = 0; i < 8; i++) bad |= ih__arith_model_init(&c->changed[i], 128);
      bad |= ih__arith_model_init(&c->channel, 3);
      bad |= ih__arith_model_init(&c->rn_gps_same, 13);
      bad |= ih__intdec_init(&c->dx, 32, 2, 8, 0);
      bad |= ih__intdec_init(&c->dy, 32, 22, 8, 0);
      break;
    case L_Z: bad |= ih__intdec_init(&c->z, 32, 20, 8, 0); break;
    case L_INTENSITY: bad |= ih__intdec_init(&c->intensity, 16, 4, 8, 0); break;
    case L_SCAN: bad |= ih__intdec_init(&c->scan, 16, 2, 8, 0); break;
    case L_SOURCE: bad |= ih__intdec_init(&c->source, 16, 1, 8, 0); break;
    case L_GPS:
      bad |= ih__arith_model_init(&c->gps_multi, GPS_MULTI_TOTAL);
      bad |= ih__arith_model_init(&c->gps_0diff, 5);
      bad |= ih__intdec_init(&c->gps, 32, 9, 8, 0);
      break;
    default: break; /* classification, flags, user data: lazily */
  }
  if (bad) free_group(c, layer);
  return bad ? -1 : 0;
}

/* Bring a layer's models to their initial state (LASzip's initSymbolModel /
 * initDecompressor); lazily created models are marked stale. */
static void reset_group(p14_ctx *c, unsigned layer) {
  switch (layer) {
    case L_XY:
      for (int i = 0; i < 8; i++) ih__arith_model_reset(&c->changed[i]);
      ih__arith_model_reset(&c->channel);
      ih__arith_model_reset(&c->rn_gps_same);
      c->nor_valid = c->rn_valid = 0;
      ih__intdec_reset(&c->dx);
      ih__intdec_reset(&c->dy);
      break;
    case L_Z: ih__intdec_reset(&c->z); break;
    case L_CLASS: c->cls_valid = 0; break;
    case L_FLAGS: c->flg_valid = 0; break;
    case L_INTENSITY: ih__intdec_reset(&c->intensity); break;
    case L_SCAN: ih__intdec_reset(&c->scan); break;
    case L_USER: c->user_valid = 0; break;
    case L_SOURCE: ih__intdec_reset(&c->source); break;
    case L_GPS:
      ih__arith_model_reset(&c->gps_multi);
      ih__arith_model_reset(&c->gps_0diff);
      ih__intdec_reset(&c->gps);
      break;
  }
}

/* LASzip's createAndInitModelsAndDecompressors: start context ci from point `from`. */
static int ctx_create(ih_lz_point14 *P, unsigned ci, const p14_point *from) {
  p14_ctx *c = &P->ctx[ci];
  for (unsigned l = 0; l < IH_LZ_P14_LAYERS; l++) {
    if (!(P->active & (1u << l))) continue;
    if (!(c->alloc & (1u << l))) {
      if (alloc_group(c, l)) {
        P->nomem = 1;
        return -1;
      }
      c->alloc |= 1u << l;
    }
    reset_group(c, l);
  }
  p14_point p = *from; /* from may be c->last itself */
  c->last = p;
  c->last.gps_change = 0;
  for (int i = 0; i < 12; i++) {
    ih_median5_init(&c->mx[i]);
    ih_median5_init(&c->my[i]);
  }
  for (int i = 0; i < 8; i++) {
    c->last_z[i] = p.Z;
    c->last_intensity[i] = p.intensity;
  }
  c->g_last = c->g_next = 0;
  memset(c->g_diff, 0, sizeof c->g_diff);
  memset(c->g_counter, 0, sizeof c->g_counter);
  c->g_time[0] = p.gps;
  c->g_time[1] = c->g_time[2] = c->g_time[3] = 0;
  c->used = 1;
  return 0;
}

ih_lz_point14 *ih__lz_point14_new(unsigned version, unsigned skip) {
  ih_lz_point14 *P = calloc(1, sizeof *P);
  if (!P) return NULL;
  P->version = version;
  unsigned req = (1u << L_XY) | (1u << L_Z);
  if (!(skip & IH_SKIP_CLASSIFICATION)) req |= (1u << L_CLASS) | (1u << L_FLAGS);
  if (!(skip & IH_SKIP_INTENSITY)) req |= 1u << L_INTENSITY;
  if (!(skip & IH_SKIP_SCAN_ANGLE)) req |= 1u << L_SCAN;
  if (!(skip & IH_SKIP_USER_DATA)) req |= 1u << L_USER;
  if (!(skip & IH_SKIP_POINT_SOURCE)) req |= 1u << L_SOURCE;
  if (!(skip & IH_SKIP_GPS_TIME)) req |= 1u << L_GPS;
  P->requested = req;
  if (ih__arith_model_init(&P->fb16, 16) || ih__arith_model_init(&P->fb64, 64) ||
      ih__arith_model_init(&P->fb256, 256)) {
    ih__lz_point14_free(P);
    return NULL;
  }
  return P;
}

void ih__lz_point14_free(ih_lz_point14 *P) {
  if (!P) return;
  for (int c = 0; c < 4; c++)
    for (unsigned l = 0; l < IH_LZ_P14_LAYERS; l++) free_group(&P->ctx[c], l);
  ih__arith_model_free(&P->fb16);
  ih__arith_model_free(&P->fb64);
  ih__arith_model_free(&P->fb256);
  free(P);
}

int ih__lz_point14_begin(ih_lz_point14 *P, const uint8_t *first, const ih_lz_layer *layers,
                         uint8_t *first_out, uint8_t *ctx) {
  p14_point f;
  p14_unpack(first, &f);
  unsigned req = P->requested;
  if (!(req & (1u << L_CLASS))) f.classification = 0;
  if (!(req & (1u << L_FLAGS))) f.class_flags = f.scan_dir = f.edge = 0;
  if (!(req & (1u << L_INTENSITY))) f.intensity = 0;
  if (!(req & (1u << L_SCAN))) f.scan_angle = 0;
  if (!(req & (1u << L_USER))) f.user_data = 0;
  if (!(req & (1u << L_SOURCE))) f.source = 0;
  if (!(req & (1u << L_GPS))) f.gps = 0;
  P->active = 1u << L_XY;
  P->nomem = P->corrupt = 0;
  for (unsigned l = 0; l < IH_LZ_P14_LAYERS; l++) {
    if (l == L_XY || ((req & (1u << l)) && layers[l].len > 0)) {
      P->active |= 1u << l;
      ih_lz_layer_open(&P->dec[l], &layers[l]);
    } else {
      memset(&P->dec[l], 0, sizeof P->dec[l]);
    }
  }
  for (int c = 0; c < 4; c++) P->ctx[c].used = 0;
  P->cur = f.channel;
  *ctx = (uint8_t)P->cur;
  p14_pack(&f, first_out);
  return ctx_create(P, P->cur, &f);
}

/* LASzip's read_gps_time, the recursion on a sequence switch turned into a loop. */
static void read_gps_time(ih_lz_point14 *P, p14_ctx *c) {
  ih_arith_decoder *d = &P->dec[L_GPS];
  for (int switches = 0;; switches++) {
    if (switches > GPS_MAX_SWITCHES) {
      P->corrupt = 1;
      return;
    }
    uint32_t last = c->g_last;
    if (c->g_diff[last] == 0) {
      uint32_t multi = ih_arith_decode_symbol(d, &c->gps_0diff);
      if (multi == 0) { /* the difference fits in 32 bits */
        c->g_diff[last] = ih__intdec_decompress(&c->gps, d, 0, 0);
        c->g_time[last] += (uint64_t)(int64_t)c->g_diff[last];
        c->g_counter[last] = 0;
      } else if (multi == 1) { /* a huge difference: a new full time */
        c->g_next = (c->g_next + 1) & 3;
        uint32_t hi = (uint32_t)ih__intdec_decompress(&c->gps, d, (int32_t)(uint32_t)(c->g_time[last] >> 32), 8);
        uint32_t lo = ih_arith_read_int(d);
        c->g_time[c->g_next] = (uint64_t)hi << 32 | lo;
        c->g_last = c->g_next;
        c->g_diff[c->g_last] = 0;
        c->g_counter[c->g_last] = 0;
      } else { /* another sequence */
        c->g_last = (last + multi - 1) & 3;
        continue;
      }
      return;
    }
    uint32_t multi = ih_arith_decode_symbol(d, &c->gps_multi);
    int32_t ld = c->g_diff[last];
    if (multi == 1) {
      c->g_time[last] += (uint64_t)(int64_t)ih__intdec_decompress(&c->gps, d, ld, 1);
      c->g_counter[last] = 0;
    } else if (multi < GPS_MULTI_CODE_FULL) {
      int32_t diff;
      if (multi == 0) {
        diff = ih__intdec_decompress(&c->gps, d, 0, 7);
        if (++c->g_counter[last] > 3) {
          c->g_diff[last] = diff;
          c->g_counter[last] = 0;
        }
      } else if (multi < GPS_MULTI) {
        int32_t pred = (int32_t)(multi * (uint32_t)ld);
        diff = ih__intdec_decompress(&c->gps, d, pred, multi < 10 ? 2 : 3);
      } else if (multi == GPS_MULTI) {
        int32_t pred = (int32_t)((uint32_t)GPS_MULTI * (uint32_t)ld);
        diff = ih__intdec_decompress(&c->gps, d, pred, 4);
        if (++c->g_counter[last] > 3) {
          c->g_diff[last] = diff;
          c->g_counter[last] = 0;
        }
      } else {
        int32_t m = GPS_MULTI - (int32_t)multi; /* -1 .. -10 */
        if (m > GPS_MULTI_MINUS) {
          diff = ih__intdec_decompress(&c->gps, d, (int32_t)((uint32_t)m * (uint32_t)ld), 5);
        } else {
          diff = ih__intdec_decompress(&c->gps, d, (int32_t)((uint32_t)GPS_MULTI_MINUS * (uint32_t)ld), 6);
          if (++c->g_counter[last] > 3) {
            c->g_diff[last] = diff;
            c->g_counter[last] = 0;
          }
        }
      }
      c->g_time[last] += (uint64_t)(int64_t)diff;
    } else if (multi == GPS_MULTI_CODE_FULL) {
      c->g_next = (c->g_next + 1) & 3;
      uint32_t hi = (uint32_t)ih__intdec_decompress(&c->gps, d, (int32_t)(uint32_t)(c->g_time[last] >> 32), 8);
      uint32_t lo = ih_arith_read_int(d);
      c->g_time[c->g_next] = (uint64_t)hi << 32 | lo;
      c->g_last = c->g_next;
      c->g_diff[c->g_last] = 0;
      c->g_counter[c->g_last] = 0;
    } else {
      c->g_last = (last + multi - GPS_MULTI_CODE_FULL) & 3;
      continue;
    }
    return;
  }
}

static inline uint32_t zero_bit_0(uint32_t k) { return k & 0xFFFFFFFEu; }

void ih__lz_point14_decode(ih_lz_point14 *P, uint8_t *out, size_t stride, size_t n, uint8_t *ctx_out) {
  const unsigned active = P->active;
  ih_arith_decoder *dxy = &P->dec[L_XY];
  for (size_t i = 0; i < n; i++, out += stride) {
    if (P->nomem) { /* a context could not be created: the batch fails in check() */
      memset(out, 0, 30);
      ctx_out[i] = 0;
      continue;
    }
    p14_ctx *c = &P->ctx[P->cur];
    p14_point *L = &c->last;

    unsigned lpr = (L->r == 1) + ((L->r >= L->n) << 1) + (L->gps_change << 2);
    uint32_t cv = ih_arith_decode_symbol(dxy, &c->changed[lpr]);
    unsigned item_ctx = 0; /* version 3: context 0 unless the channel changes here */

    if (cv & (1u << 6)) { /* scanner channel changed */
      uint32_t diff = ih_arith_decode_symbol(dxy, &c->channel);
      unsigned sc = (P->cur + diff + 1) & 3;
      if (!P->ctx[sc].used && ctx_create(P, sc, L)) {
        memset(out, 0, 30);
        ctx_out[i] = 0;
        continue;
      }
      P->cur = sc;
      item_ctx = sc;
      c = &P->ctx[sc];
      L = &c->last;
      L->channel = (uint8_t)sc;
    }
    if (P->version >= 4) item_ctx = P->cur;
    ctx_out[i] = (uint8_t)item_ctx;

    const uint32_t point_source_change = cv & (1u << 5);
    const uint32_t gps_change = (cv >> 4) & 1;
    const uint32_t scan_angle_change = cv & (1u << 3);

    /* returns */
    uint32_t n_ret = L->n, r;
    if (cv & (1u << 2)) {
      ih_arith_model *m = ih_lz_lazy_model(c->nor, &c->nor_alloc, &c->nor_valid, L->n, 16,
                                           &P->fb16, &P->nomem);
      n_ret = ih_arith_decode_symbol(dxy, m);
      L->n = (uint8_t)n_ret;
    }
    switch (cv & 3) {
      case 0: r = L->r; break;
      case 1: r = (L->r + 1u) & 15; break;
      case 2: r = (L->r + 15u) & 15; break;
      default:
        if (gps_change) {
          ih_arith_model *m = ih_lz_lazy_model(c->rn, &c->rn_alloc, &c->rn_valid, L->r, 16,
                                               &P->fb16, &P->nomem);
          r = ih_arith_decode_symbol(dxy, m);
        } else {
          uint32_t sym = ih_arith_decode_symbol(dxy, &c->rn_gps_same);
          r = (L->r + sym + 2) & 15;
        }
        break;
    }
    L->r = (uint8_t)r;
    const unsigned m6 = return_map_6ctx[n_ret][r];
    const unsigned l8 = return_level_8ctx[n_ret][r];
    const unsigned cpr = (r == 1 ? 2u : 0u) + (r >= n_ret ? 1u : 0u);
    const unsigned single = (n_ret == 1);

    /* X and Y */
    unsigned mi = (m6 << 1) | gps_change;
    int32_t diff = ih__intdec_decompress(&c->dx, dxy, c->mx[mi].v[2], single);
    L->X = (int32_t)((uint32_t)L->X + (uint32_t)diff);
    ih_median5_add(&c->mx[mi], diff);
    uint32_t kb = c->dx.k;
    diff = ih__intdec_decompress(&c->dy, dxy, c->my[mi].v[2], single + (kb < 20 ? zero_bit_0(kb) : 20));
    L->Y = (int32_t)((uint32_t)L->Y + (uint32_t)diff);
    ih_median5_add(&c->my[mi], diff);

    if (active & (1u << L_Z)) {
      kb = (c->dx.k + c->dy.k) / 2;
      L->Z = ih__intdec_decompress(&c->z, &P->dec[L_Z], c->last_z[l8],
                                   single + (kb < 18 ? zero_bit_0(kb) : 18));
      c->last_z[l8] = L->Z;
    }
    if (active & (1u << L_CLASS)) {
      unsigned ccc = ((L->classification & 0x1Fu) << 1) + (cpr == 3);
      ih_arith_model *m = ih_lz_lazy_model(c->cls, &c->cls_alloc, &c->cls_valid, ccc, 256,
                                           &P->fb256, &P->nomem);
      L->classification = (uint8_t)ih_arith_decode_symbol(&P->dec[L_CLASS], m);
    }
    if (active & (1u << L_FLAGS)) {
      unsigned lf = (unsigned)L->edge << 5 | (unsigned)L->scan_dir << 4 | L->class_flags;
      ih_arith_model *m = ih_lz_lazy_model(c->flg, &c->flg_alloc, &c->flg_valid, lf, 64,
                                           &P->fb64, &P->nomem);
      uint32_t f = ih_arith_decode_symbol(&P->dec[L_FLAGS], m);
      L->edge = (f >> 5) & 1;
      L->scan_dir = (f >> 4) & 1;
      L->class_flags = f & 15;
    }
    if (active & (1u << L_INTENSITY)) {
      unsigned ii = (cpr << 1) | gps_change;
      L->intensity = (uint16_t)ih__intdec_decompress(&c->intensity, &P->dec[L_INTENSITY],
                                                     c->last_intensity[ii], cpr);
      c->last_intensity[ii] = L->intensity;
    }
    if ((active & (1u << L_SCAN)) && scan_angle_change)
      L->scan_angle = (int16_t)(uint16_t)ih__intdec_decompress(&c->scan, &P->dec[L_SCAN],
                                                               L->scan_angle, gps_change);
    if (active & (1u << L_USER)) {
      ih_arith_model *m = ih_lz_lazy_model(c->user, &c->user_alloc, &c->user_valid,
                                           L->user_data >> 2, 256, &P->fb256, &P->nomem);
      L->user_data = (uint8_t)ih_arith_decode_symbol(&P->dec[L_USER], m);
    }
    if ((active & (1u << L_SOURCE)) && point_source_change)
      L->source = (uint16_t)ih__intdec_decompress(&c->source, &P->dec[L_SOURCE], L->source, 0);
    if ((active & (1u << L_GPS)) && gps_change) {
      read_gps_time(P, c);
      L->gps = c->g_time[c->g_last];
    }
    p14_pack(L, out);
    L->gps_change = (uint8_t)gps_change;
  }
}

ih_status ih__lz_point14_check(const ih_lz_point14 *P, ih_error *err) {
  if (P->nomem) return ih_fail(err, IH_ERR_NOMEM, "out of memory for the POINT14 models");
  for (unsigned l = 0; l < IH_LZ_P14_LAYERS; l++)
    if ((P->active & (1u << l)) && P->dec[l].overrun > IH_LZ_MAX_OVERRUN)
      return ih_fail(err, IH_ERR_FORMAT,
                     "POINT14 layer '%s' was read %u bytes past its end (corrupt or truncated chunk)",
                     layer_names[l], P->dec[l].overrun - IH_LZ_MAX_OVERRUN);
  if (P->corrupt)
    return ih_fail(err, IH_ERR_FORMAT,
                   "POINT14 layer 'GPS time' switches time sequence more than %d times for one point (corrupt chunk)",
                   GPS_MAX_SWITCHES);
  return IH_OK;
}
