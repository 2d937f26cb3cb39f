/* src/contour/marching.c: contour lines of a DEM by marching squares, assembled on the
 * fly along the active edge (thesis §2.3.1 and §3.2.1).
 *
 * The grid of samples (pixel centres) is scanned cell by cell, row by row (north to
 * south), west to east. A cell's 4 corners are classified against every level it spans
 * at once (a sample's level index k(z) is the largest k with base + k*interval <= z, so
 * "above level k" is k(z) >= k, computed once per sample). The 4-bit configuration
 * (bit0 NW, bit1 NE, bit2 SE, bit3 SW: the corners clockwise) indexes a rule that says
 * which edges the directed segments join: going round the cell clockwise, an edge whose
 * first corner is above and second below is an ENTRY (the contour, higher ground on its
 * right, walks into the cell there), the opposite an EXIT; each segment runs entry ->
 * exit. Non-saddle cells have one of each; saddles (5, 10) two, paired by the saddle
 * rule (contour.h).
 *
 * On-the-fly assembly, no segment soup and no coordinate matching: the north and west
 * edges of the current cell were already seen (as the south edge of the cell above and
 * the east edge of the cell to the west); a per-level "active edge" table maps each of
 * them to the line piece that ends there (H: one slot per column and level for the
 * horizontal edges of the front, V: one per level for the vertical edge). A segment
 * from an old edge extends that piece (append at its head / prepend at its tail), a
 * segment between two old edges merges two pieces or closes a ring, a segment between
 * two new edges starts a piece. Each piece records the slots of its two open ends, so a
 * merge can re-point the far end's slot to the surviving piece (the thesis's map
 * update). Merges copy the shorter piece into the longer (pieces are double-ended
 * buffers), so assembly is O(n log n) at worst and O(n) in practice.
 *
 * Edges: the table is only read for an old edge when the cell across it is valid (all
 * 4 corners present) and the edge is crossed at that level; the cell across then has
 * necessarily written the slot, so stale entries are never read and nothing needs
 * clearing. Old edges whose cell across is missing or outside the grid, and new edges
 * whose cell across will be missing or outside, are DEAD: a line ends there, open. This
 * is the "padding" of the thesis, made explicit: outside the grid and missing cells
 * behave as cells that are never contoured, which leaves no special case in the scan
 * and keeps lines that leave the tile open (the thesis padded with -inf instead, which
 * closes every line along the border).
 *
 * Why not GDAL's GDALContourGenerate: it extends lines half a pixel past the outermost
 * samples, knows only the fixed saddle rule, and its segment merger is the slow part
 * the thesis's approach avoids (bench/bench_contour.sh compares the two).
 */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "isohyp/contour.h"
#include "isohyp/cost.h"

enum { SLOT_DEAD = -1 };
enum { ST_OPEN = 0, ST_CLOSED = 1, ST_FREE = 2 };
enum { E_N = 0, E_E = 1, E_S = 2, E_W = 3 };

typedef struct piece {
  double *buf;          /* 2*cap doubles */
  uint32_t cap, lo, hi; /* the points are [lo, hi) */
  int32_t kk;           /* level slot: level index kmin + 1 + kk */
  int32_t tail, head;   /* slots of the two ends: >= 0 H, SLOT_DEAD, <= -2 V[-2 - slot] */
  int state;
} piece;

typedef struct ms {
  const ih_raster *r;
  double base, iv, eta;
  int32_t kmin;
  size_t K;     /* levels tracked: kmin+1 .. kmin+K */
  int32_t *H;   /* (nx-1)*K */
  int32_t *V;   /* K */
  piece *pc;
  size_t npc, cappc;
  int32_t *fl;  /* free pieces */
  size_t nfl, capfl;
  int nomem;
} ms;

static inline double level_of(const ms *m, int32_t k) { return m->base + (double)k * m->iv; }

static inline int32_t level_index(double z, double base, double iv) {
  int32_t k = (int32_t)floor((z - base) / iv);
  while (base + (double)(k + 1) * iv <= z) k++;
  while (base + (double)k * iv > z) k--;
  return k;
}

/* ---- pieces: double-ended point buffers ---- */

static int piece_grow(piece *p, uint32_t front, uint32_t back) {
  uint64_t n = p->hi - p->lo;
  uint64_t cap = 2 * (n + front + back) + 16;
  if (cap > UINT32_MAX) return -1;
  double *nb = malloc((size_t)cap * 2 * sizeof(double));
  if (!nb) return -1;
  uint64_t slack = cap - n - front - back;
  uint64_t lo = front + (front > back ? slack * 3 / 4 : slack / 4);
  if (n) memcpy(nb + 2 * lo, p->buf + 2 * (size_t)p->lo, (size_t)n * 2 * sizeof(double));
  free(p->buf);
  p->buf = nb;
  p->cap = (uint32_t)cap;
  p->lo = (uint32_t)lo;
  p->hi = (uint32_t)(lo + n);
  return 0;
}

static inline void push_back(ms *m, piece *p, double x, double y) {
  if (p->hi == p->cap && piece_grow(p, 0, 1)) {
    m->nomem = 1;
    return;
  }
  p->buf[2 * (size_t)p->hi] = x;
  p->buf[2 * (size_t)p->hi + 1] = y;
  p->hi++;
}

static inline void push_front(ms *m, piece *p, double x, double y) {
  if (p->lo == 0 && piece_grow(p, 1, 0)) {
    m->nomem = 1;
    return;
  }
  p->lo--;
  p->buf[2 * (size_t)p->lo] = x;
  p->buf[2 * (size_t)p->lo + 1] = y;
}

static int32_t piece_new(ms *m, int32_t kk) {
  int32_t id;
  if (m->nfl) {
    id = m->fl[--m->nfl];
  } else {
    if (m->npc == m->cappc) {
      size_t nc = m->cappc ? 2 * m->cappc : 1024;
      if (nc > INT32_MAX) {
        m->nomem = 1;
        return -1;
      }
      piece *np = realloc(m->pc, nc * sizeof *np);
      if (!np) {
        m->nomem = 1;
        return -1;
      }
      m->pc = np;
      m->cappc = nc;
    }
    id = (int32_t)m->npc++;
    piece *p = &m->pc[id];
    p->buf = NULL;
    p->cap = p->lo = p->hi = 0;
  }
  piece *p = &m->pc[id];
  p->lo = p->hi = p->cap / 2;
  p->kk = kk;
  p->tail = p->head = SLOT_DEAD;
  p->state = ST_OPEN;
  return id;
}

static void piece_release(ms *m, int32_t id) {
  m->pc[id].state = ST_FREE;
  if (m->nfl == m->capfl) {
    size_t nc = m->capfl ? 2 * m->capfl : 256;
    int32_t *nf = realloc(m->fl, nc * sizeof *nf);
    if (!nf) return; /* the piece is simply not reused */
    m->fl = nf;
    m->capfl = nc;
  }
  m->fl[m->nfl++] = id;
}

static inline void slot_set(ms *m, int32_t slot, int32_t id) {
  if (slot >= 0) m->H[slot] = id;
  else if (slot <= -2) m->V[-2 - slot] = id;
}

/* ---- crossing points ---- */

/* Fraction from sample a to sample b where the level L is crossed; a sample exactly at
 * L is raised by eta (see contour.h). */
static inline double frac(double za, double zb, double L, double eta) {
  if (za == L) za = L + eta;
  else if (zb == L) zb = L + eta;
  return (L - za) / (zb - za);
}

/* Crossing on the horizontal edge from sample (i,j) to (i+1,j). */
static inline void hpoint(const ms *m, size_t i, size_t j, double L, double *x, double *y) {
  const ih_raster *r = m->r;
  const float *row = r->z + j * r->nx;
  double s = frac(row[i], row[i + 1], L, m->eta);
  *x = r->x0 + ((double)i + 0.5 + s) * r->dx;
  *y = r->y0 - ((double)j + 0.5) * r->dy;
}

/* Crossing on the vertical edge from sample (i,j) to (i,j+1). */
static inline void vpoint(const ms *m, size_t i, size_t j, double L, double *x, double *y) {
  const ih_raster *r = m->r;
  double s = frac(r->z[j * r->nx + i], r->z[(j + 1) * r->nx + i], L, m->eta);
  *x = r->x0 + ((double)i + 0.5) * r->dx;
  *y = r->y0 - ((double)j + 0.5 + s) * r->dy;
}

/* The state of one cell for one level. */
typedef struct cellctx {
  size_t i, j;
  int32_t kk;
  double L;
  int32_t id[4];   /* per edge: the piece ending at an old live edge, else -1 */
  int32_t slot[4]; /* per edge: the slot a new end there gets */
} cellctx;

static inline void edge_point(const ms *m, const cellctx *c, int e, double *x, double *y) {
  switch (e) {
    case E_N: hpoint(m, c->i, c->j, c->L, x, y); break;
    case E_S: hpoint(m, c->i, c->j + 1, c->L, x, y); break;
    case E_W: vpoint(m, c->i, c->j, c->L, x, y); break;
    default: vpoint(m, c->i + 1, c->j, c->L, x, y); break;
  }
}

/* One directed segment from edge ein to edge eout. */
static void segment(ms *m, const cellctx *c, int ein, int eout) {
  int32_t a = c->id[ein], b = c->id[eout];
  double x, y;
  if (a >= 0 && b >= 0) {
    piece *pa = &m->pc[a], *pb = &m->pc[b];
    if (a == b) { /* close the ring */
      push_back(m, pa, pa->buf[2 * (size_t)pa->lo], pa->buf[2 * (size_t)pa->lo + 1]);
      pa->state = ST_CLOSED;
      pa->head = pa->tail = SLOT_DEAD;
      return;
    }
    uint32_t na = pa->hi - pa->lo, nb = pb->hi - pb->lo;
    if (na >= nb) { /* a then b, kept in a */
      if (pa->cap - pa->hi < nb && piece_grow(pa, 0, nb)) {
        m->nomem = 1;
        return;
      }
      memcpy(pa->buf + 2 * (size_t)pa->hi, pb->buf + 2 * (size_t)pb->lo,
             (size_t)nb * 2 * sizeof(double));
      pa->hi += nb;
      pa->head = pb->head;
      slot_set(m, pa->head, a);
      piece_release(m, b);
    } else { /* a then b, kept in b */
      if (pb->lo < na && piece_grow(pb, na, 0)) {
        m->nomem = 1;
        return;
      }
      pb->lo -= na;
      memcpy(pb->buf + 2 * (size_t)pb->lo, pa->buf + 2 * (size_t)pa->lo,
             (size_t)na * 2 * sizeof(double));
      pb->tail = pa->tail;
      slot_set(m, pb->tail, b);
      piece_release(m, a);
    }
  } else if (a >= 0) {
    edge_point(m, c, eout, &x, &y);
    piece *p = &m->pc[a];
    push_back(m, p, x, y);
    p->head = c->slot[eout];
    slot_set(m, p->head, a);
  } else if (b >= 0) {
    edge_point(m, c, ein, &x, &y);
    piece *p = &m->pc[b];
    push_front(m, p, x, y);
    p->tail = c->slot[ein];
    slot_set(m, p->tail, b);
  } else {
    int32_t id = piece_new(m, c->kk);
    if (id < 0) return;
    piece *p = &m->pc[id];
    if (p->cap < 2 && piece_grow(p, 0, 2)) {
      m->nomem = 1;
      return;
    }
    edge_point(m, c, ein, &x, &y);
    push_back(m, p, x, y);
    edge_point(m, c, eout, &x, &y);
    push_back(m, p, x, y);
    p->tail = c->slot[ein];
    p->head = c->slot[eout];
    slot_set(m, p->tail, id);
    slot_set(m, p->head, id);
  }
}

/* Entry and exit edge of a non-saddle configuration (bit e: corner e above; edge e
 * runs from corner e to corner e+1 clockwise). */
typedef struct rule {
  int8_t in, out;
} rule;

static void rules_init_table(rule *t) {
  for (int cfg = 0; cfg < 16; cfg++) {
    t[cfg].in = t[cfg].out = -1;
    for (int e = 0; e < 4; e++) {
      int a = (cfg >> e) & 1, b = (cfg >> ((e + 1) & 3)) & 1;
      if (a && !b) t[cfg].in = (int8_t)e;
      if (!a && b) t[cfg].out = (int8_t)e;
    }
  }
}

static ih_status extract(const ih_raster *r, const ih_contour_options *o, ih_contour_set *out,
                         ih_error *err) {
  ms m = {0};
  ih_status st = IH_OK;
  size_t nx = r->nx, ny = r->ny;
  /* The level range of the data. */
  double zmin = INFINITY, zmax = -INFINITY;
  for (size_t n = nx * ny, q = 0; q < n; q++) {
    float v = r->z[q];
    if (ih_raster_missing(r, v)) continue;
    if (v < zmin) zmin = v;
    if (v > zmax) zmax = v;
  }
  if (!(zmin <= zmax)) return IH_OK; /* no data at all */
  if (!isfinite(zmin) || !isfinite(zmax))
    return ih_fail(err, IH_ERR_ARG, "the DEM holds infinite values");
  double qlo = (zmin - o->base) / o->interval, qhi = (zmax - o->base) / o->interval;
  if (fabs(qlo) > 1e9 || fabs(qhi) > 1e9)
    return ih_fail(err, IH_ERR_ARG,
                   "levels %g + k*%g are too far from or too dense in the DEM's range %g..%g",
                   o->base, o->interval, zmin, zmax);
  /* bounded work: levels x cells (include/isohyp/cost.h) */
  if ((st = ih_cost_check_levels(zmin, zmax, o->base, o->interval, NULL, err))) return st;
  m.r = r;
  m.base = o->base;
  m.iv = o->interval;
  m.eta = fmin(1e-6, o->interval / 1024);
  m.kmin = level_index(zmin, m.base, m.iv);
  int32_t kmax = level_index(zmax, m.base, m.iv);
  m.K = (size_t)(kmax - m.kmin);
  if (m.K == 0) return IH_OK;
  if (m.K > (1u << 20) || (double)m.K * (double)(nx - 1) > (double)(1u << 28))
    return ih_fail(err, IH_ERR_ARG,
                   "%zu levels (interval %g over %g..%g) on %zu columns are too many to track",
                   m.K, o->interval, zmin, zmax, nx);
  rule rl[16];
  rules_init_table(rl);
  m.H = malloc((nx - 1) * m.K * sizeof(int32_t));
  m.V = malloc(m.K * sizeof(int32_t));
  int32_t *krow = malloc(2 * nx * sizeof(int32_t));
  uint8_t *cv = calloc(3 * nx, 1);
  if (!m.H || !m.V || !krow || !cv) {
    st = ih_fail(err, IH_ERR_NOMEM, "no memory for the contour tables (%zu levels)", m.K);
    goto done;
  }
  /* cv rows: cell validity of rows j-1, j, j+1 (rotating). */
  uint8_t *cvp = cv, *cvc = cv + nx, *cvn = cv + 2 * nx;
  int32_t *k0 = krow, *k1 = krow + nx;
#define MISS(i, j) ih_raster_missing(r, r->z[(size_t)(j) * nx + (i)])
#define CELL_VALID(i, j) (!MISS(i, j) && !MISS((i) + 1, j) && !MISS(i, (j) + 1) && !MISS((i) + 1, (j) + 1))
  for (size_t i = 0; i + 1 < nx; i++) cvc[i] = ny >= 2 && CELL_VALID(i, 0);
  for (size_t i = 0; i < nx; i++) {
    float v = r->z[i];
    k0[i] = ih_raster_missing(r, v) ? INT32_MIN : level_index(v, m.base, m.iv);
  }
  const int saddle_fixed = o->saddle == IH_SADDLE_FIXED;
  for (size_t j = 0; j + 1 < ny && !m.nomem; j++) {
    const float *z0 = r->z + j * nx, *z1 = z0 + nx;
    for (size_t i = 0; i < nx; i++)
      k1[i] = ih_raster_missing(r, z1[i]) ? INT32_MIN : level_index(z1[i], m.base, m.iv);
    for (size_t i = 0; i + 1 < nx; i++) cvn[i] = j + 2 < ny && CELL_VALID(i, j + 1);
    for (size_t i = 0; i + 1 < nx; i++) {
      if (!cvc[i]) continue;
      int32_t c0 = k0[i], c1 = k0[i + 1], c2 = k1[i + 1], c3 = k1[i];
      if (c0 == c1 && c1 == c2 && c2 == c3) continue;
      int32_t mn = c0, mx = c0;
      if (c1 < mn) mn = c1;
      if (c1 > mx) mx = c1;
      if (c2 < mn) mn = c2;
      if (c2 > mx) mx = c2;
      if (c3 < mn) mn = c3;
      if (c3 > mx) mx = c3;
      int alive_n = j > 0 && cvp[i], alive_w = i > 0 && cvc[i - 1];
      int alive_s = cvn[i], alive_e = i + 2 < nx && cvc[i + 1];
      double centre = 0.25 * ((double)z0[i] + (double)z0[i + 1] + (double)z1[i + 1] + (double)z1[i]);
      cellctx c;
      c.i = i;
      c.j = j;
      for (int32_t k = mn + 1; k <= mx; k++) {
        int cfg = (c0 >= k) | (c1 >= k) << 1 | (c2 >= k) << 2 | (c3 >= k) << 3;
        c.kk = k - m.kmin - 1;
        c.L = level_of(&m, k);
        size_t hs = i * m.K + (size_t)c.kk;
        int cn = ((cfg ^ (cfg >> 1)) & 1), cw = ((cfg ^ (cfg >> 3)) & 1);
        c.id[E_N] = (cn && alive_n) ? m.H[hs] : -1;
        c.id[E_W] = (cw && alive_w) ? m.V[c.kk] : -1;
        c.id[E_S] = c.id[E_E] = -1;
        c.slot[E_N] = c.slot[E_W] = SLOT_DEAD; /* a new end on an old edge is a dead end */
        c.slot[E_S] = alive_s ? (int32_t)hs : SLOT_DEAD;
        c.slot[E_E] = alive_e ? -2 - c.kk : SLOT_DEAD;
        if (cfg == 5 || cfg == 10) {
          /* joined: the two corners above are connected through the cell. */
          int joined = saddle_fixed ? cfg == 5 : centre >= c.L;
          if (cfg == 5) { /* NW, SE above */
            if (joined) {
              segment(&m, &c, E_N, E_E);
              segment(&m, &c, E_S, E_W);
            } else {
              segment(&m, &c, E_N, E_W);
              segment(&m, &c, E_S, E_E);
            }
          } else { /* NE, SW above */
            if (joined) {
              segment(&m, &c, E_W, E_N);
              segment(&m, &c, E_E, E_S);
            } else {
              segment(&m, &c, E_E, E_N);
              segment(&m, &c, E_W, E_S);
            }
          }
        } else {
          segment(&m, &c, rl[cfg].in, rl[cfg].out);
        }
      }
    }
    int32_t *kt = k0;
    k0 = k1;
    k1 = kt;
    uint8_t *ct = cvp;
    cvp = cvc;
    cvc = cvn;
    cvn = ct;
  }
#undef CELL_VALID
#undef MISS
  if (m.nomem) {
    st = ih_fail(err, IH_ERR_NOMEM, "no memory for the contour lines");
    goto done;
  }
  /* Collect: count per level, then copy into one pool, ascending level. */
  size_t nlines = 0, npts = 0;
  size_t *per = calloc(m.K + 1, sizeof(size_t));
  if (!per) {
    st = ih_fail(err, IH_ERR_NOMEM, "no memory");
    goto done;
  }
  for (size_t q = 0; q < m.npc; q++) {
    piece *p = &m.pc[q];
    if (p->state == ST_FREE) continue;
    if (p->state == ST_OPEN && (p->head != SLOT_DEAD || p->tail != SLOT_DEAD)) {
      free(per);
      st = ih_fail(err, IH_ERR_UNSUPPORTED, "internal error: a contour end was left unmatched");
      goto done;
    }
    nlines++;
    npts += p->hi - p->lo;
    per[p->kk + 1]++;
  }
  for (size_t k = 1; k <= m.K; k++) per[k] += per[k - 1];
  out->lines = malloc((nlines ? nlines : 1) * sizeof *out->lines);
  out->pool_ = malloc((npts ? npts : 1) * 2 * sizeof(double));
  if (!out->lines || !out->pool_) {
    free(per);
    free(out->lines);
    free(out->pool_);
    out->lines = NULL;
    out->pool_ = NULL;
    st = ih_fail(err, IH_ERR_NOMEM, "no memory for %zu contour vertices", npts);
    goto done;
  }
  /* Vertex offsets follow the line order. */
  for (size_t q = 0; q < m.npc; q++) {
    piece *p = &m.pc[q];
    if (p->state == ST_FREE) continue;
    ih_polyline *l = &out->lines[per[p->kk]++];
    l->level = level_of(&m, m.kmin + 1 + p->kk);
    l->closed = p->state == ST_CLOSED;
    l->n = p->hi - p->lo;
    l->xy = p->buf + 2 * (size_t)p->lo; /* temporarily: copied below */
  }
  free(per);
  double *dst = out->pool_;
  for (size_t q = 0; q < nlines; q++) {
    ih_polyline *l = &out->lines[q];
    memcpy(dst, l->xy, l->n * 2 * sizeof(double));
    l->xy = dst;
    dst += 2 * l->n;
  }
  out->count = nlines;
done:
  for (size_t q = 0; q < m.npc; q++) free(m.pc[q].buf);
  free(m.pc);
  free(m.fl);
  free(m.H);
  free(m.V);
  free(krow);
  free(cv);
  return st;
}

void ih_contour_options_default(ih_contour_options *o) {
  o->interval = 5;
  o->base = 0;
  o->saddle = IH_SADDLE_MEAN;
}

ih_status ih_contours_extract(const ih_raster *dem, const ih_contour_options *opt,
                              ih_contour_set *out, ih_error *err) {
  ih_contour_options def;
  if (!opt) {
    ih_contour_options_default(&def);
    opt = &def;
  }
  memset(out, 0, sizeof *out);
  if (!(opt->interval > 0) || !isfinite(opt->interval) || !isfinite(opt->base))
    return ih_fail(err, IH_ERR_ARG, "contour interval %g / base %g: the interval must be > 0",
                   opt->interval, opt->base);
  if (opt->saddle != IH_SADDLE_MEAN && opt->saddle != IH_SADDLE_FIXED)
    return ih_fail(err, IH_ERR_ARG, "unknown saddle rule %d", (int)opt->saddle);
  if (!dem || !dem->z) return ih_fail(err, IH_ERR_ARG, "no DEM given");
  out->interval = opt->interval;
  out->base = opt->base;
  if (dem->nx < 2 || dem->ny < 2) return IH_OK;
  return extract(dem, opt, out, err);
}

size_t ih_contour_set_vertices(const ih_contour_set *set) {
  size_t n = 0;
  for (size_t i = 0; i < set->count; i++) n += set->lines[i].n;
  return n;
}

void ih_contour_set_free(ih_contour_set *set) {
  if (!set) return;
  free(set->lines);
  free(set->pool_);
  memset(set, 0, sizeof *set);
}
