/* tests/unit/laz_test_encoder.c: the test-only LAZ encoder of laz_test_encoder.h (LASzip
 * 3.4's arithmetic encoder, integer compressor and layered point-14 writers, ported). */
#include "laz_test_encoder.h"

#include <stdlib.h>
#include <string.h>

#include "base/ih_base.h"

/* ---------- byte buffer ---------- */
void tb_put(tbuf *b, uint8_t v) {
  if (b->n == b->cap) {
    b->cap = b->cap ? 2 * b->cap : 256;
    b->p = realloc(b->p, b->cap);
  }
  b->p[b->n++] = v;
}
void tb_put32(tbuf *b, uint32_t v) {
  for (int i = 0; i < 4; i++) tb_put(b, (uint8_t)(v >> (8 * i)));
}
void tb_append(tbuf *b, const uint8_t *p, size_t n) {
  for (size_t i = 0; i < n; i++) tb_put(b, p[i]);
}

/* ---------- LASzip's ArithmeticEncoder ---------- */
static void put(enc *e, uint8_t b) {
  if (e->n == e->cap) {
    e->cap = e->cap ? 2 * e->cap : 4096;
    e->buf = realloc(e->buf, e->cap);
    if (!e->buf) abort();
  }
  e->buf[e->n++] = b;
}

void enc_init(enc *e) {
  memset(e, 0, sizeof *e);
  e->length = IH_AC_MAX_LENGTH;
}

void enc_restart(enc *e) {
  e->n = 0;
  e->base = 0;
  e->length = IH_AC_MAX_LENGTH;
}

static void propagate_carry(enc *e) {
  size_t i = e->n;
  while (i > 0 && e->buf[i - 1] == 0xFF) e->buf[--i] = 0;
  if (i > 0) e->buf[i - 1]++;
}

static void renorm(enc *e) {
  do {
    put(e, (uint8_t)(e->base >> 24));
    e->base <<= 8;
  } while ((e->length <<= 8) < IH_AC_MIN_LENGTH);
}

void enc_done(enc *e) {
  uint32_t init_base = e->base;
  int another = 1;
  if (e->length > 2 * IH_AC_MIN_LENGTH) {
    e->base += IH_AC_MIN_LENGTH;
    e->length = IH_AC_MIN_LENGTH >> 1;
  } else {
    e->base += IH_AC_MIN_LENGTH >> 1;
    e->length = IH_AC_MIN_LENGTH >> 9;
    another = 0;
  }
  if (init_base > e->base) propagate_carry(e);
  renorm(e);
  put(e, 0);
  put(e, 0);
  if (another) put(e, 0);
}

void enc_bit(enc *e, ih_arith_bit_model *m, uint32_t sym) {
  uint32_t x = m->bit_0_prob * (e->length >> IH_BM_LENGTH_SHIFT);
  if (sym == 0) {
    e->length = x;
    ++m->bit_0_count;
  } else {
    uint32_t init_base = e->base;
    e->base += x;
    e->length -= x;
    if (init_base > e->base) propagate_carry(e);
  }
  if (e->length < IH_AC_MIN_LENGTH) renorm(e);
  if (--m->bits_until_update == 0) ih__arith_bit_model_update(m);
}

void enc_symbol(enc *e, ih_arith_model *m, uint32_t sym) {
  uint32_t x, init_base = e->base;
  if (sym == m->last_symbol) {
    x = m->distribution[sym] * (e->length >> IH_DM_LENGTH_SHIFT);
    e->base += x;
    e->length -= x;
  } else {
    x = m->distribution[sym] * (e->length >>= IH_DM_LENGTH_SHIFT);
    e->base += x;
    e->length = m->distribution[sym + 1] * e->length - x;
  }
  if (init_base > e->base) propagate_carry(e);
  if (e->length < IH_AC_MIN_LENGTH) renorm(e);
  ++m->symbol_count[sym];
  if (--m->symbols_until_update == 0) ih__arith_model_update(m);
}

void enc_raw(enc *e, uint32_t shift, uint32_t sym) {
  uint32_t init_base = e->base;
  e->base += sym * (e->length >>= shift);
  if (init_base > e->base) propagate_carry(e);
  if (e->length < IH_AC_MIN_LENGTH) renorm(e);
}

void enc_short(enc *e, uint32_t v) { enc_raw(e, 16, v & 0xFFFF); }
void enc_bits(enc *e, uint32_t bits, uint32_t sym) {
  if (bits > 19) {
    enc_short(e, sym & 0xFFFF);
    sym >>= 16;
    bits -= 16;
  }
  enc_raw(e, bits, sym);
}
void enc_byte(enc *e, uint32_t v) { enc_raw(e, 8, v & 0xFF); }
void enc_int(enc *e, uint32_t v) {
  enc_short(e, v & 0xFFFF);
  enc_short(e, v >> 16);
}
void enc_int64(enc *e, uint64_t v) {
  enc_int(e, (uint32_t)v);
  enc_int(e, (uint32_t)(v >> 32));
}

/* ---------- LASzip's IntegerCompressor, compression side ---------- */

/* The corrector c of one integer, in the models of m (its bit count into m->k). */
static void write_corrector(ih_int_decompressor *m, enc *e, int32_t c, ih_arith_model *mbits) {
  uint32_t c1 = c <= 0 ? 0u - (uint32_t)c : (uint32_t)c - 1u;
  uint32_t k = 0;
  while (c1) {
    c1 >>= 1;
    k++;
  }
  m->k = k;
  enc_symbol(e, mbits, k);
  if (k) {
    if (k < 32) {
      uint32_t u = (uint32_t)c;
      if (c < 0) u += (uint32_t)((1u << k) - 1);
      else u -= 1;
      if (k <= m->bits_high) {
        enc_symbol(e, &m->m_corr[k], u);
      } else {
        uint32_t k1 = k - m->bits_high;
        uint32_t lo = u & ((1u << k1) - 1);
        enc_symbol(e, &m->m_corr[k], u >> k1);
        enc_bits(e, k1, lo);
      }
    }
  } else {
    enc_bit(e, &m->m_corr0, (uint32_t)c);
  }
}

void int_compress_models(ih_int_decompressor *m, enc *e, int32_t pred, int32_t real, uint32_t ctx) {
  int32_t corr = (int32_t)((uint32_t)real - (uint32_t)pred);
  if (corr < m->corr_min) corr = (int32_t)((uint32_t)corr + m->corr_range);
  else if (corr > m->corr_max) corr = (int32_t)((uint32_t)corr - m->corr_range);
  write_corrector(m, e, corr, &m->m_bits[ctx]);
}

void int_compress(intenc *ic, enc *e, int32_t pred, int32_t real, uint32_t ctx) {
  int_compress_models(&ic->m, e, pred, real, ctx);
  ic->k = ic->m.k;
}

/* ---------- the point, unpacked ---------- */
typedef struct {
  int32_t X, Y, Z;
  uint32_t intensity, r, n, class_flags, channel, scan_dir, edge, classification, user_data;
  int32_t scan_angle;
  uint32_t source;
  uint64_t gps;
  int gps_change;
} tp14;

static void tp14_read(const uint8_t *b, tp14 *p) {
  p->X = (int32_t)ih_le32(b);
  p->Y = (int32_t)ih_le32(b + 4);
  p->Z = (int32_t)ih_le32(b + 8);
  p->intensity = b[12] | b[13] << 8;
  p->r = b[14] & 15;
  p->n = b[14] >> 4;
  p->class_flags = b[15] & 15;
  p->channel = (b[15] >> 4) & 3;
  p->scan_dir = (b[15] >> 6) & 1;
  p->edge = b[15] >> 7;
  p->classification = b[16];
  p->user_data = b[17];
  p->scan_angle = (int16_t)(b[18] | b[19] << 8);
  p->source = b[20] | b[21] << 8;
  p->gps = (uint64_t)ih_le32(b + 22) | (uint64_t)ih_le32(b + 26) << 32;
  p->gps_change = 0;
}

/* LASzip's median of 5 (as laszip_common_v2.hpp), written again for the encoder. */
typedef struct {
  int32_t v[5];
  int high;
} tmed;
static void tmed_init(tmed *m) {
  memset(m, 0, sizeof *m);
  m->high = 1;
}
static void tmed_add(tmed *m, int32_t x) {
  int32_t *v = m->v;
  if (m->high) {
    if (x < v[2]) {
      v[4] = v[3], v[3] = v[2];
      if (x < v[0]) v[2] = v[1], v[1] = v[0], v[0] = x;
      else if (x < v[1]) v[2] = v[1], v[1] = x;
      else v[2] = x;
    } else {
      if (x < v[3]) v[4] = v[3], v[3] = x;
      else v[4] = x;
      m->high = 0;
    }
  } else {
    if (v[2] < x) {
      v[0] = v[1], v[1] = v[2];
      if (v[4] < x) v[2] = v[3], v[3] = v[4], v[4] = x;
      else if (v[3] < x) v[2] = v[3], v[3] = x;
      else v[2] = x;
    } else {
      if (v[1] < x) v[0] = v[1], v[1] = x;
      else v[0] = x;
      m->high = 1;
    }
  }
}

static const uint8_t t_map6[16][16] = {
    {0, 1, 2, 3, 4, 5, 3, 4, 4, 5, 5, 5, 5, 5, 5, 5}, {1, 0, 1, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3},
    {2, 1, 2, 4, 4, 4, 4, 4, 4, 4, 4, 3, 3, 3, 3, 3}, {3, 3, 4, 5, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4},
    {4, 3, 4, 4, 5, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4}, {5, 3, 4, 4, 4, 5, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4},
    {3, 3, 4, 4, 4, 4, 5, 4, 4, 4, 4, 4, 4, 4, 4, 4}, {4, 3, 4, 4, 4, 4, 4, 5, 4, 4, 4, 4, 4, 4, 4, 4},
    {4, 3, 4, 4, 4, 4, 4, 4, 5, 4, 4, 4, 4, 4, 4, 4}, {5, 3, 4, 4, 4, 4, 4, 4, 4, 5, 4, 4, 4, 4, 4, 4},
    {5, 3, 4, 4, 4, 4, 4, 4, 4, 4, 5, 4, 4, 4, 4, 4}, {5, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5, 4, 4, 4},
    {5, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5, 5, 4, 4}, {5, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5, 5, 4},
    {5, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5, 5}, {5, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5}};
/* number_return_level_8ctx is min(|n - r|, 7) */
static unsigned t_level8(unsigned n, unsigned r) {
  unsigned d = n > r ? n - r : r - n;
  return d > 7 ? 7 : d;
}

/* ---------- POINT14 writer ---------- */
typedef struct {
  int unused;
  tp14 last;
  uint32_t last_intensity[8];
  tmed mx[12], my[12];
  int32_t last_z[8];
  ih_arith_model changed[8], channel, rn_gps_same, nor[16], rn[16], cls[64], flg[64], user[64];
  ih_arith_model gps_multi, gps_0diff;
  ih_int_decompressor dx, dy, z, intensity, scan, source, gps;
  uint32_t g_last, g_next;
  uint64_t g_time[4];
  int32_t g_diff[4], g_counter[4];
} tp14_ctx;

typedef struct {
  unsigned version, cur;
  enc e[9];
  int changed[9];
  tp14_ctx c[4];
} tp14w;

static void tp14w_create(tp14w *w, unsigned version) {
  memset(w, 0, sizeof *w);
  w->version = version;
  for (int k = 0; k < 4; k++) {
    tp14_ctx *c = &w->c[k];
    for (int i = 0; i < 8; i++) ih__arith_model_init(&c->changed[i], 128);
    ih__arith_model_init(&c->channel, 3);
    ih__arith_model_init(&c->rn_gps_same, 13);
    for (int i = 0; i < 16; i++) ih__arith_model_init(&c->nor[i], 16), ih__arith_model_init(&c->rn[i], 16);
    for (int i = 0; i < 64; i++) {
      ih__arith_model_init(&c->cls[i], 256);
      ih__arith_model_init(&c->flg[i], 64);
      ih__arith_model_init(&c->user[i], 256);
    }
    ih__arith_model_init(&c->gps_multi, 515);
    ih__arith_model_init(&c->gps_0diff, 5);
    ih__intdec_init(&c->dx, 32, 2, 8, 0);
    ih__intdec_init(&c->dy, 32, 22, 8, 0);
    ih__intdec_init(&c->z, 32, 20, 8, 0);
    ih__intdec_init(&c->intensity, 16, 4, 8, 0);
    ih__intdec_init(&c->scan, 16, 2, 8, 0);
    ih__intdec_init(&c->source, 16, 1, 8, 0);
    ih__intdec_init(&c->gps, 32, 9, 8, 0);
  }
}

static void tp14w_free(tp14w *w) {
  for (int k = 0; k < 4; k++) {
    tp14_ctx *c = &w->c[k];
    for (int i = 0; i < 8; i++) ih__arith_model_free(&c->changed[i]);
    ih__arith_model_free(&c->channel);
    ih__arith_model_free(&c->rn_gps_same);
    for (int i = 0; i < 16; i++) ih__arith_model_free(&c->nor[i]), ih__arith_model_free(&c->rn[i]);
    for (int i = 0; i < 64; i++) {
      ih__arith_model_free(&c->cls[i]);
      ih__arith_model_free(&c->flg[i]);
      ih__arith_model_free(&c->user[i]);
    }
    ih__arith_model_free(&c->gps_multi);
    ih__arith_model_free(&c->gps_0diff);
    ih__intdec_free(&c->dx);
    ih__intdec_free(&c->dy);
    ih__intdec_free(&c->z);
    ih__intdec_free(&c->intensity);
    ih__intdec_free(&c->scan);
    ih__intdec_free(&c->source);
    ih__intdec_free(&c->gps);
  }
  for (int i = 0; i < 9; i++) free(w->e[i].buf);
}

static void tp14w_ctx_init(tp14w *w, unsigned k, const tp14 *from) {
  tp14_ctx *c = &w->c[k];
  for (int i = 0; i < 8; i++) ih__arith_model_reset(&c->changed[i]);
  ih__arith_model_reset(&c->channel);
  ih__arith_model_reset(&c->rn_gps_same);
  for (int i = 0; i < 16; i++) ih__arith_model_reset(&c->nor[i]), ih__arith_model_reset(&c->rn[i]);
  for (int i = 0; i < 64; i++) {
    ih__arith_model_reset(&c->cls[i]);
    ih__arith_model_reset(&c->flg[i]);
    ih__arith_model_reset(&c->user[i]);
  }
  ih__arith_model_reset(&c->gps_multi);
  ih__arith_model_reset(&c->gps_0diff);
  ih__intdec_reset(&c->dx);
  ih__intdec_reset(&c->dy);
  ih__intdec_reset(&c->z);
  ih__intdec_reset(&c->intensity);
  ih__intdec_reset(&c->scan);
  ih__intdec_reset(&c->source);
  ih__intdec_reset(&c->gps);
  for (int i = 0; i < 12; i++) tmed_init(&c->mx[i]), tmed_init(&c->my[i]);
  tp14 p = *from;
  for (int i = 0; i < 8; i++) c->last_z[i] = p.Z, c->last_intensity[i] = p.intensity;
  c->g_last = c->g_next = 0;
  memset(c->g_diff, 0, sizeof c->g_diff);
  memset(c->g_counter, 0, sizeof c->g_counter);
  c->g_time[0] = p.gps;
  c->g_time[1] = c->g_time[2] = c->g_time[3] = 0;
  c->last = p;
  c->last.gps_change = 0;
  c->unused = 0;
}

static unsigned tp14w_init(tp14w *w, const uint8_t *item) {
  tp14 p;
  tp14_read(item, &p);
  for (int i = 0; i < 9; i++) enc_restart(&w->e[i]), w->changed[i] = 0;
  for (int k = 0; k < 4; k++) w->c[k].unused = 1;
  w->cur = p.channel;
  tp14w_ctx_init(w, w->cur, &p);
  return w->cur;
}

static int fits32(int64_t d) { return d == (int64_t)(int32_t)d; }

static void tp14w_gps(tp14w *w, tp14_ctx *c, uint64_t t) {
  enc *e = &w->e[8];
  uint32_t last = c->g_last;
  int64_t d64 = (int64_t)(t - c->g_time[last]);
  if (c->g_diff[last] == 0) {
    if (fits32(d64)) {
      enc_symbol(e, &c->gps_0diff, 0);
      int_compress_models(&c->gps, e, 0, (int32_t)d64, 0);
      c->g_diff[last] = (int32_t)d64;
      c->g_counter[last] = 0;
    } else {
      for (uint32_t i = 1; i < 4; i++) {
        if (fits32((int64_t)(t - c->g_time[(last + i) & 3]))) {
          enc_symbol(e, &c->gps_0diff, i + 1);
          c->g_last = (last + i) & 3;
          tp14w_gps(w, c, t);
          return;
        }
      }
      enc_symbol(e, &c->gps_0diff, 1);
      int_compress_models(&c->gps, e, (int32_t)(uint32_t)(c->g_time[last] >> 32), (int32_t)(uint32_t)(t >> 32), 8);
      enc_int(e, (uint32_t)t);
      c->g_next = (c->g_next + 1) & 3;
      c->g_last = c->g_next;
      c->g_diff[c->g_last] = 0;
      c->g_counter[c->g_last] = 0;
    }
    c->g_time[c->g_last] = t;
    return;
  }
  if (fits32(d64)) {
    int32_t diff = (int32_t)d64, ld = c->g_diff[last];
    float mf = (float)diff / (float)ld;
    int32_t multi = mf >= 0 ? (int32_t)(mf + 0.5f) : (int32_t)(mf - 0.5f);
    if (mf > 1e9f) multi = 1000000;
    if (mf < -1e9f) multi = -1000000;
    if (multi == 1) {
      enc_symbol(e, &c->gps_multi, 1);
      int_compress_models(&c->gps, e, ld, diff, 1);
      c->g_counter[last] = 0;
    } else if (multi > 0) {
      if (multi < 500) {
        enc_symbol(e, &c->gps_multi, (uint32_t)multi);
        int_compress_models(&c->gps, e, (int32_t)((uint32_t)multi * (uint32_t)ld), diff, multi < 10 ? 2 : 3);
      } else {
        enc_symbol(e, &c->gps_multi, 500);
        int_compress_models(&c->gps, e, (int32_t)(500u * (uint32_t)ld), diff, 4);
        if (++c->g_counter[last] > 3) c->g_diff[last] = diff, c->g_counter[last] = 0;
      }
    } else if (multi < 0) {
      if (multi > -10) {
        enc_symbol(e, &c->gps_multi, (uint32_t)(500 - multi));
        int_compress_models(&c->gps, e, (int32_t)((uint32_t)multi * (uint32_t)ld), diff, 5);
      } else {
        enc_symbol(e, &c->gps_multi, 510);
        int_compress_models(&c->gps, e, (int32_t)((uint32_t)-10 * (uint32_t)ld), diff, 6);
        if (++c->g_counter[last] > 3) c->g_diff[last] = diff, c->g_counter[last] = 0;
      }
    } else {
      enc_symbol(e, &c->gps_multi, 0);
      int_compress_models(&c->gps, e, 0, diff, 7);
      if (++c->g_counter[last] > 3) c->g_diff[last] = diff, c->g_counter[last] = 0;
    }
  } else {
    for (uint32_t i = 1; i < 4; i++) {
      if (fits32((int64_t)(t - c->g_time[(last + i) & 3]))) {
        enc_symbol(e, &c->gps_multi, 511 + i);
        c->g_last = (last + i) & 3;
        tp14w_gps(w, c, t);
        return;
      }
    }
    enc_symbol(e, &c->gps_multi, 511);
    int_compress_models(&c->gps, e, (int32_t)(uint32_t)(c->g_time[last] >> 32), (int32_t)(uint32_t)(t >> 32), 8);
    enc_int(e, (uint32_t)t);
    c->g_next = (c->g_next + 1) & 3;
    c->g_last = c->g_next;
    c->g_diff[c->g_last] = 0;
    c->g_counter[c->g_last] = 0;
  }
  c->g_time[c->g_last] = t;
}

/* Returns the context handed to the other items. */
static unsigned tp14w_write(tp14w *w, const uint8_t *item) {
  tp14 p;
  tp14_read(item, &p);
  tp14 *last = &w->c[w->cur].last;
  unsigned lpr = (last->r == 1) + ((last->r >= last->n) << 1) + (last->gps_change ? 4 : 0);
  unsigned sc = p.channel, ctx_out = 0;
  if (sc != w->cur && !w->c[sc].unused) last = &w->c[sc].last;
  int ps_change = p.source != last->source, gps_change = p.gps != last->gps,
      sa_change = p.scan_angle != last->scan_angle;
  unsigned last_n = last->n, last_r = last->r, n = p.n, r = p.r;
  unsigned cv = (sc != w->cur) << 6 | ps_change << 5 | gps_change << 4 | sa_change << 3 | (n != last_n) << 2;
  if (r != last_r) {
    if (r == ((last_r + 1) & 15)) cv |= 1;
    else if (r == ((last_r + 15) & 15)) cv |= 2;
    else cv |= 3;
  }
  enc *exy = &w->e[0];
  enc_symbol(exy, &w->c[w->cur].changed[lpr], cv);
  if (cv & 64) {
    int diff = (int)sc - (int)w->cur;
    enc_symbol(exy, &w->c[w->cur].channel, (uint32_t)(diff > 0 ? diff - 1 : diff + 4 - 1));
    if (w->c[sc].unused) {
      tp14w_ctx_init(w, sc, &w->c[w->cur].last);
      last = &w->c[sc].last;
    }
    w->cur = sc;
    ctx_out = sc;
  }
  if (w->version >= 4) ctx_out = w->cur;
  tp14_ctx *c = &w->c[w->cur];
  if (cv & 4) enc_symbol(exy, &c->nor[last_n], n);
  if ((cv & 3) == 3) {
    if (gps_change) enc_symbol(exy, &c->rn[last_r], r);
    else {
      int diff = (int)r - (int)last_r;
      enc_symbol(exy, &c->rn_gps_same, (uint32_t)(diff > 1 ? diff - 2 : diff + 16 - 2));
    }
  }
  unsigned m = t_map6[n][r], l = t_level8(n, r);
  unsigned cpr = (r == 1 ? 2 : 0) + (r >= n ? 1 : 0);
  unsigned mi = (m << 1) | (unsigned)gps_change;
  int32_t diff = (int32_t)((uint32_t)p.X - (uint32_t)last->X);
  int_compress_models(&c->dx, exy, c->mx[mi].v[2], diff, n == 1);
  tmed_add(&c->mx[mi], diff);
  uint32_t kb = c->dx.k;
  diff = (int32_t)((uint32_t)p.Y - (uint32_t)last->Y);
  int_compress_models(&c->dy, exy, c->my[mi].v[2], diff, (n == 1) + (kb < 20 ? (kb & ~1u) : 20));
  tmed_add(&c->my[mi], diff);
  kb = (c->dx.k + c->dy.k) / 2;
  int_compress_models(&c->z, &w->e[1], c->last_z[l], p.Z, (n == 1) + (kb < 18 ? (kb & ~1u) : 18));
  c->last_z[l] = p.Z;
  if (p.classification != last->classification) w->changed[2] = 1;
  enc_symbol(&w->e[2], &c->cls[((last->classification & 0x1F) << 1) + (cpr == 3)], p.classification);
  unsigned lf = last->edge << 5 | last->scan_dir << 4 | last->class_flags;
  unsigned f = p.edge << 5 | p.scan_dir << 4 | p.class_flags;
  if (f != lf) w->changed[3] = 1;
  enc_symbol(&w->e[3], &c->flg[lf], f);
  if (p.intensity != last->intensity) w->changed[4] = 1;
  unsigned ii = (cpr << 1) | (unsigned)gps_change;
  int_compress_models(&c->intensity, &w->e[4], (int32_t)c->last_intensity[ii], (int32_t)p.intensity, cpr);
  c->last_intensity[ii] = p.intensity;
  if (sa_change) {
    w->changed[5] = 1;
    int_compress_models(&c->scan, &w->e[5], last->scan_angle, p.scan_angle, (uint32_t)gps_change);
  }
  if (p.user_data != last->user_data) w->changed[6] = 1;
  enc_symbol(&w->e[6], &c->user[last->user_data / 4], p.user_data);
  if (ps_change) {
    w->changed[7] = 1;
    int_compress_models(&c->source, &w->e[7], (int32_t)last->source, (int32_t)p.source, 0);
  }
  if (gps_change) {
    w->changed[8] = 1;
    tp14w_gps(w, c, p.gps);
  }
  *last = p;
  last->gps_change = gps_change;
  return ctx_out;
}

/* ---------- RGB14 / RGBNIR14 / BYTE14 / WAVEPACKET14 writers (context rule of LASzip's writers) ---------- */
typedef struct {
  unsigned type, size, version, cur;
  int unused[4];
  uint8_t last[4][64];
  ih_arith_model m[4][64]; /* RGB: 0 used, 1..6 diffs; NIR: 7 used, 8..9 diffs; BYTE: per byte;
                              WAVEPACKET: 0 index, 1..4 offset choice */
  ih_int_decompressor wic[4][4]; /* WAVEPACKET: offset diff, size, return point, xyz */
  int32_t w_last_diff[4];
  uint32_t w_sym[4];
  enc e[64];
  int changed[64];
  unsigned n_layers;
} tother;

static void to_create(tother *o, unsigned type, unsigned size, unsigned version) {
  memset(o, 0, sizeof *o);
  o->type = type, o->size = size, o->version = version;
  o->n_layers = type == IH_LAZ_ITEM_BYTE14 ? size : type == IH_LAZ_ITEM_RGBNIR14 ? 2 : 1;
  for (int k = 0; k < 4; k++) {
    if (type == IH_LAZ_ITEM_BYTE14) {
      for (unsigned i = 0; i < size; i++) ih__arith_model_init(&o->m[k][i], 256);
    } else if (type == IH_LAZ_ITEM_WAVEPACKET14) {
      ih__arith_model_init(&o->m[k][0], 256);
      for (int i = 1; i <= 4; i++) ih__arith_model_init(&o->m[k][i], 4);
      for (int i = 0; i < 4; i++) ih__intdec_init(&o->wic[k][i], 32, i == 3 ? 3 : 1, 8, 0);
    } else {
      ih__arith_model_init(&o->m[k][0], 128);
      for (int i = 1; i <= 6; i++) ih__arith_model_init(&o->m[k][i], 256);
      ih__arith_model_init(&o->m[k][7], 4);
      ih__arith_model_init(&o->m[k][8], 256);
      ih__arith_model_init(&o->m[k][9], 256);
    }
  }
}
static void to_free(tother *o) {
  for (int k = 0; k < 4; k++)
    for (int i = 0; i < 64; i++) ih__arith_model_free(&o->m[k][i]);
  for (int k = 0; k < 4; k++)
    for (int i = 0; i < 4; i++) ih__intdec_free(&o->wic[k][i]);
  for (int i = 0; i < 64; i++) free(o->e[i].buf);
}
static void to_ctx_init(tother *o, unsigned k, const uint8_t *from) {
  for (int i = 0; i < 64; i++)
    if (o->m[k][i].distribution) ih__arith_model_reset(&o->m[k][i]);
  for (int i = 0; i < 4; i++)
    if (o->wic[k][i].m_bits) ih__intdec_reset(&o->wic[k][i]);
  o->w_last_diff[k] = 0;
  o->w_sym[k] = 0;
  uint8_t tmp[64];
  memcpy(tmp, from, o->size);
  memcpy(o->last[k], tmp, o->size);
  o->unused[k] = 0;
}
static void to_init(tother *o, const uint8_t *item, unsigned ctx) {
  for (unsigned i = 0; i < o->n_layers; i++) enc_restart(&o->e[i]), o->changed[i] = 0;
  for (int k = 0; k < 4; k++) o->unused[k] = 1;
  o->cur = ctx;
  to_ctx_init(o, ctx, item);
}
static unsigned g16(const uint8_t *p, int i) { return p[2 * i] | p[2 * i + 1] << 8; }
static uint32_t fold8(int v) { return (uint32_t)v & 0xFF; }
static int clamp8(int v) { return v <= 0 ? 0 : v >= 255 ? 255 : v; }

static void to_write(tother *o, const uint8_t *item, unsigned ctx) {
  uint8_t *last = o->last[o->cur];
  if (o->cur != ctx) {
    o->cur = ctx;
    if (o->unused[ctx]) {
      to_ctx_init(o, ctx, last);
      last = o->last[ctx];
    }
    if (o->version >= 4) last = o->last[ctx];
  }
  ih_arith_model *m = o->m[o->cur];
  if (o->type == IH_LAZ_ITEM_WAVEPACKET14) {
    unsigned k = o->cur;
    enc *e = &o->e[0];
    if (memcmp(item, last, 29)) o->changed[0] = 1;
    enc_symbol(e, &m[0], item[0]);
    uint64_t off = (uint64_t)ih_le32(item + 1) | (uint64_t)ih_le32(item + 5) << 32;
    uint64_t loff = (uint64_t)ih_le32(last + 1) | (uint64_t)ih_le32(last + 5) << 32;
    int64_t d64 = (int64_t)(off - loff);
    if (fits32(d64)) {
      int32_t d = (int32_t)d64;
      if (d == 0) {
        enc_symbol(e, &m[1 + o->w_sym[k]], 0);
        o->w_sym[k] = 0;
      } else if (d == (int32_t)ih_le32(last + 9)) {
        enc_symbol(e, &m[1 + o->w_sym[k]], 1);
        o->w_sym[k] = 1;
      } else {
        enc_symbol(e, &m[1 + o->w_sym[k]], 2);
        o->w_sym[k] = 2;
        int_compress_models(&o->wic[k][0], e, o->w_last_diff[k], d, 0);
        o->w_last_diff[k] = d;
      }
    } else {
      enc_symbol(e, &m[1 + o->w_sym[k]], 3);
      o->w_sym[k] = 3;
      enc_int(e, (uint32_t)off);
      enc_int(e, (uint32_t)(off >> 32));
    }
    int_compress_models(&o->wic[k][1], e, (int32_t)ih_le32(last + 9), (int32_t)ih_le32(item + 9), 0);
    int_compress_models(&o->wic[k][2], e, (int32_t)ih_le32(last + 13), (int32_t)ih_le32(item + 13), 0);
    for (unsigned j = 0; j < 3; j++)
      int_compress_models(&o->wic[k][3], e, (int32_t)ih_le32(last + 17 + 4 * j), (int32_t)ih_le32(item + 17 + 4 * j), j);
    memcpy(last, item, 29);
    return;
  }
  if (o->type == IH_LAZ_ITEM_BYTE14) {
    for (unsigned i = 0; i < o->size; i++) {
      int d = item[i] - last[i];
      enc_symbol(&o->e[i], &m[i], fold8(d));
      if (d) o->changed[i] = 1, last[i] = item[i];
    }
    return;
  }
  unsigned L[4], I[4];
  for (int i = 0; i < 4; i++) L[i] = g16(last, i), I[i] = i < 3 || o->type == IH_LAZ_ITEM_RGBNIR14 ? g16(item, i) : 0;
  unsigned sym = ((L[0] & 0xFF) != (I[0] & 0xFF)) | ((L[0] & 0xFF00) != (I[0] & 0xFF00)) << 1 |
                 ((L[1] & 0xFF) != (I[1] & 0xFF)) << 2 | ((L[1] & 0xFF00) != (I[1] & 0xFF00)) << 3 |
                 ((L[2] & 0xFF) != (I[2] & 0xFF)) << 4 | ((L[2] & 0xFF00) != (I[2] & 0xFF00)) << 5;
  sym |= ((I[0] & 0xFF) != (I[1] & 0xFF) || (I[0] & 0xFF) != (I[2] & 0xFF) || (I[0] & 0xFF00) != (I[1] & 0xFF00) ||
          (I[0] & 0xFF00) != (I[2] & 0xFF00)) << 6;
  enc *e = &o->e[0];
  enc_symbol(e, &m[0], sym);
  int dl = 0, dh = 0;
  if (sym & 1) dl = (int)(I[0] & 255) - (int)(L[0] & 255), enc_symbol(e, &m[1], fold8(dl));
  if (sym & 2) dh = (int)(I[0] >> 8) - (int)(L[0] >> 8), enc_symbol(e, &m[2], fold8(dh));
  if (sym & 64) {
    if (sym & 4) enc_symbol(e, &m[3], fold8((int)(I[1] & 255) - clamp8(dl + (int)(L[1] & 255))));
    if (sym & 16) {
      dl = (dl + (int)(I[1] & 255) - (int)(L[1] & 255)) / 2;
      enc_symbol(e, &m[5], fold8((int)(I[2] & 255) - clamp8(dl + (int)(L[2] & 255))));
    }
    if (sym & 8) enc_symbol(e, &m[4], fold8((int)(I[1] >> 8) - clamp8(dh + (int)(L[1] >> 8))));
    if (sym & 32) {
      dh = (dh + (int)(I[1] >> 8) - (int)(L[1] >> 8)) / 2;
      enc_symbol(e, &m[6], fold8((int)(I[2] >> 8) - clamp8(dh + (int)(L[2] >> 8))));
    }
  }
  if (sym) o->changed[0] = 1;
  if (o->type == IH_LAZ_ITEM_RGBNIR14) {
    unsigned s2 = ((L[3] & 0xFF) != (I[3] & 0xFF)) | ((L[3] & 0xFF00) != (I[3] & 0xFF00)) << 1;
    enc_symbol(&o->e[1], &m[7], s2);
    if (s2 & 1) enc_symbol(&o->e[1], &m[8], fold8((int)(I[3] & 255) - (int)(L[3] & 255)));
    if (s2 & 2) enc_symbol(&o->e[1], &m[9], fold8((int)(I[3] >> 8) - (int)(L[3] >> 8)));
    if (s2) o->changed[1] = 1;
  }
  memcpy(last, item, o->size);
}

/* ---------- a whole chunk ---------- */
void t_encode_chunk(const tlayout *lay, const uint8_t *recs, size_t n, tbuf *out) {
  size_t rs = 0;
  for (unsigned i = 0; i < lay->n_items; i++) rs += lay->items[i].size;
  tp14w *pw = malloc(sizeof *pw);
  tother *ow = malloc(sizeof *ow * lay->n_items);
  tp14w_create(pw, lay->items[0].version);
  for (unsigned i = 1; i < lay->n_items; i++)
    to_create(&ow[i], lay->items[i].type, lay->items[i].size, lay->items[i].version);
  out->n = 0;
  tb_append(out, recs, rs);
  unsigned ctx = tp14w_init(pw, recs);
  size_t off = 30;
  for (unsigned i = 1; i < lay->n_items; i++) {
    to_init(&ow[i], recs + off, ctx);
    off += lay->items[i].size;
  }
  for (size_t p = 1; p < n; p++) {
    const uint8_t *r = recs + p * rs;
    ctx = tp14w_write(pw, r);
    off = 30;
    for (unsigned i = 1; i < lay->n_items; i++) {
      to_write(&ow[i], r + off, ctx);
      off += lay->items[i].size;
    }
  }
  tb_put32(out, (uint32_t)n);
  /* POINT14: XY and Z always, the others only when they changed */
  for (int i = 0; i < 9; i++) {
    if (i < 2 || pw->changed[i]) enc_done(&pw->e[i]);
    tb_put32(out, i < 2 || pw->changed[i] ? (uint32_t)pw->e[i].n : 0);
  }
  for (unsigned i = 1; i < lay->n_items; i++)
    for (unsigned j = 0; j < ow[i].n_layers; j++) {
      if (ow[i].changed[j]) enc_done(&ow[i].e[j]);
      tb_put32(out, ow[i].changed[j] ? (uint32_t)ow[i].e[j].n : 0);
    }
  for (int i = 0; i < 9; i++)
    if (i < 2 || pw->changed[i]) tb_append(out, pw->e[i].buf, pw->e[i].n);
  for (unsigned i = 1; i < lay->n_items; i++)
    for (unsigned j = 0; j < ow[i].n_layers; j++)
      if (ow[i].changed[j]) tb_append(out, ow[i].e[j].buf, ow[i].e[j].n);
  tp14w_free(pw);
  for (unsigned i = 1; i < lay->n_items; i++) to_free(&ow[i]);
  free(pw);
  free(ow);
}

