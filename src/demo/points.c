/* src/demo/points.c: the lidar points of a survey of the synthetic terrain (see
 * isohyp/demo.h for the model).
 *
 * Pulses: each 1 m cell (iu, iv) draws its pulses from its own stream, seeded by a hash
 * of the cell, so the output does not depend on the order cells are visited in. The
 * pulse density is the requested point density divided by the mean number of returns
 * per pulse, measured first on 40 sample rows of the same model.
 * Trees: one candidate per 5 m cell (jittered), present with the probability the planted
 * vegetation gives (plant_vegetation.c: 0.8 in forest), none on the lake or in the stream; 65 % conifers (conical crowns, radius 0.16 h) and broadleaves
 * (ellipsoidal crowns, radius 0.26 h); heights 8–25 m. A pulse's returns: the crowns it
 * hits, top down (first-hit probability 0.9), an echo inside a crown, a low-vegetation or undergrowth
 * echo with the planting's probability and heights, and the ground if energy is left; echoes closer than
 * 1.2 m (0.8 m to the ground) merge into the upper one, as a real receiver's pulse
 * width does. Intensity: reflectance (foliage 0.45, ground 0.38 ± 15 %, the wet stream
 * bed 0.18, water 0.08) times the pulse energy share of the return. With lake_no_returns
 * the lake gives none (issue 13's lake without returns). With reed_margin, 45 % of the
 * pulses on the lake's shallow margin (under IH_DEMO_SHALLOW_DEPTH deep) meet a reed
 * 0.3-2 m above the water (class 3, low vegetation, reflectance 0.45, a share of the
 * energy 0.3-0.6) and give a water return under it when it is more than 0.8 m above the
 * water and energy is left (60 %): emergent vegetation, what shallow water (302) shows.
 * GPS time: north–south flight lines 180 m apart flown at 60 m/s, alternating.
 * Written here, not taken from a lidar simulator (HELIOS++ and the like are large C++
 * programs needing scene files): the demo needs only plausible points with a truth.
 */
#include <limits.h>
#include <stdlib.h>
#include <string.h>

#include "demo/terrain_internal.h"

#define TREE_CELL 5.0
#define TREE_REACH 7.5 /* the widest crown radius */
#define TREE_SLOTS 8   /* tree rows cached (a pulse row needs at most 5) */
#define MAX_RET 5

typedef struct tree {
  double u, v, top, base, R2, R;
  int type; /* 0 none, 1 conifer (cone), 2 broadleaf (ellipsoid) */
} tree;

typedef struct gen {
  const ih_demo_terrain *t;
  long i0;
  size_t ncols;
  long slot_j[TREE_SLOTS];
  tree *slots; /* TREE_SLOTS × ncols */
  double noise;
  int lake_no_returns;
  double t0;
  int roof_class; /* 6, or 1 with unclassified_roofs */
  int reed_margin;
} gen;

typedef struct ret {
  double z;
  int cls;
  double refl, share;
} ret;

void ih_demo_points_options_default(ih_demo_points_options *o) {
  memset(o, 0, sizeof *o);
  o->density = 10.0;
  o->ground_noise = 0.03;
}

static void tree_compute(const ih_demo_terrain *t, long i, long j, tree *tr) {
  ih_rng r = {ih_hash3(t->salt_tree, i, j)};
  memset(tr, 0, sizeof *tr);
  double u = (i + ih_rng_range(&r, 0.1, 0.9)) * TREE_CELL;
  double v = (j + ih_rng_range(&r, 0.1, 0.9)) * TREE_CELL;
  ih_demo_plant pl;
  ih__demo_plant_at(t, u, v, &pl);
  double p = pl.tree_p;
  if (pl.scattered && ((i & 1) || (j & 1))) p = 0; /* scattered trees: a candidate every 10 m */
  if (ih_rng_uniform(&r) >= p) return;
  double zg = ih__demo_ground_local(t, u, v);
  double a, d;
  ih_demo_valley_frame(t, u, v, &a, &d);
  if (fabs(d) < 2.5 || ih__demo_water_local(t, u, v, zg)) return;
  int conifer = ih_rng_uniform(&r) < 0.65;
  double h = ih_rng_range(&r, 8.0, 25.0);
  tr->u = u;
  tr->v = v;
  tr->top = zg + h;
  if (conifer) {
    tr->type = 1;
    tr->R = 0.16 * h + ih_rng_range(&r, 0, 0.6);
    tr->base = zg + h * ih_rng_range(&r, 0.25, 0.45);
  } else {
    tr->type = 2;
    tr->R = fmin(TREE_REACH, 0.26 * h * ih_rng_range(&r, 0.85, 1.1));
    tr->base = zg + h * ih_rng_range(&r, 0.35, 0.55);
  }
  tr->R2 = tr->R * tr->R;
}

static const tree *tree_row(gen *g, long j) {
  int s = (int)(((j % TREE_SLOTS) + TREE_SLOTS) % TREE_SLOTS);
  tree *row = g->slots + (size_t)s * g->ncols;
  if (g->slot_j[s] != j) {
    for (size_t c = 0; c < g->ncols; c++) tree_compute(g->t, g->i0 + (long)c, j, &row[c]);
    g->slot_j[s] = j;
  }
  return row;
}

typedef struct hit {
  double top, bottom;
  int type;
} hit;

static void add_ret(ret *out, int *n, double z, int cls, double refl, double share) {
  if (*n >= MAX_RET) return;
  out[*n].z = z;
  out[*n].cls = cls;
  out[*n].refl = refl;
  out[*n].share = share;
  (*n)++;
}

static int veg_class(double hag) { return hag < 2.0 ? 3 : hag < 5.0 ? 4 : 5; }

/* The returns of one pulse at (u, v), top down; returns how many. */
static int pulse(gen *g, double u, double v, ih_rng *r, ret *out, double *zground) {
  const ih_demo_terrain *t = g->t;
  double zg = ih__demo_ground_local(t, u, v);
  *zground = zg;
  int n = 0;
  double roof;
  if (ih__demo_roof_at(t, u, v, &roof)) { /* a planted building (plant_buildings.c) */
    add_ret(out, &n, roof + 0.03 * ih_rng_normal(r), g->roof_class, 0.3, 1.0);
    return n;
  }
  if (ih__demo_water_local(t, u, v, zg)) {
    if (g->reed_margin && t->l_level - zg < IH_DEMO_SHALLOW_DEPTH && ih_rng_uniform(r) < 0.45) {
      double hz = ih_rng_range(r, 0.3, 2.0), share = ih_rng_range(r, 0.3, 0.6);
      add_ret(out, &n, t->l_level + hz, 3, 0.45, share);
      if (!g->lake_no_returns && hz > 0.8 && ih_rng_uniform(r) < 0.6)
        add_ret(out, &n, t->l_level + 0.02 * ih_rng_normal(r), 9, 0.08, 1.0 - share);
      return n;
    }
    if (!g->lake_no_returns && ih_rng_uniform(r) < 0.6)
      add_ret(out, &n, t->l_level + 0.02 * ih_rng_normal(r), 9, 0.08, 1.0);
    return n;
  }
  hit hits[16];
  int nh = 0;
  long j0 = (long)floor((v - TREE_REACH) / TREE_CELL), j1 = (long)floor((v + TREE_REACH) / TREE_CELL);
  long c0 = (long)floor((u - TREE_REACH) / TREE_CELL) - g->i0;
  long c1 = (long)floor((u + TREE_REACH) / TREE_CELL) - g->i0;
  if (c0 < 0) c0 = 0;
  if (c1 >= (long)g->ncols) c1 = (long)g->ncols - 1;
  for (long j = j0; j <= j1; j++) {
    const tree *row = tree_row(g, j);
    for (long c = c0; c <= c1 && nh < 16; c++) {
      const tree *tr = &row[c];
      if (!tr->type) continue;
      double du = u - tr->u, dv = v - tr->v, d2 = du * du + dv * dv;
      if (d2 >= tr->R2) continue;
      double q = sqrt(d2) / tr->R;
      hit *h = &hits[nh++];
      h->type = tr->type;
      if (tr->type == 1) {
        h->top = tr->top - (tr->top - tr->base) * q;
        h->bottom = tr->base;
      } else {
        double mid = 0.5 * (tr->top + tr->base), hh = 0.5 * (tr->top - tr->base);
        double s = sqrt(1 - q * q);
        h->top = mid + hh * s;
        h->bottom = mid - hh * s;
      }
    }
  }
  for (int a = 1; a < nh; a++) /* top down */
    for (int b = a; b > 0 && hits[b].top > hits[b - 1].top; b--) {
      hit x = hits[b];
      hits[b] = hits[b - 1];
      hits[b - 1] = x;
    }
  double energy = 1.0;
  for (int k = 0; k < nh && k < 2 && energy > 0; k++) {
    const hit *h = &hits[k];
    double last = n ? out[n - 1].z : INFINITY;
    if (h->top > last - 1.2) continue; /* merges with the echo above */
    if (ih_rng_uniform(r) < (k == 0 ? 0.9 : 0.6)) {
      double share = energy * ih_rng_range(r, 0.3, 0.6);
      add_ret(out, &n, h->top, veg_class(h->top - zg), 0.45, share);
      energy -= share;
      last = h->top;
    }
    double upper = fmin(last - 1.2, h->top); /* the top itself when its echo was missed */
    if (ih_rng_uniform(r) < 0.45 && upper > h->bottom) {
      double z = ih_rng_range(r, h->bottom, upper), share = energy * ih_rng_range(r, 0.2, 0.4);
      add_ret(out, &n, z, veg_class(z - zg), 0.45, share);
      energy -= share;
    }
    if (ih_rng_uniform(r) < (h->type == 1 ? 0.35 : 0.2)) energy = 0; /* the crown stops it */
  }
  ih_demo_plant pl;
  ih__demo_plant_at(t, u, v, &pl); /* the planted low vegetation (plant_vegetation.c) */
  double lp = pl.low_p > 0 ? pl.low_p : pl.under_p;
  double lo = pl.low_p > 0 ? pl.low_lo : pl.under_lo, hi = pl.low_p > 0 ? pl.low_hi : pl.under_hi;
  if (energy > 0 && lp > 0 && ih_rng_uniform(r) < lp) {
    double z = zg + ih_rng_range(r, lo, hi);
    if (!n || z < out[n - 1].z - 1.2) {
      double share = energy * ih_rng_range(r, 0.4, 0.7);
      add_ret(out, &n, z, veg_class(z - zg), 0.45, share);
      energy -= share;
    }
    if (ih_rng_uniform(r) < 0.3) energy = 0;
  }
  if (energy > 0) {
    double z = zg + g->noise * ih_rng_normal(r);
    if (!n || z < out[n - 1].z - 0.8) {
      double a, d;
      ih_demo_valley_frame(t, u, v, &a, &d);
      double refl = fabs(d) < 2.5 ? 0.18
                                  : 0.38 * (1 + 0.15 * ih_demo_noise(t, u / 10, v / 10, t->salt_shrub + 2) / 0.7);
      add_ret(out, &n, z, 2, refl, energy);
    }
  }
  return n;
}

static double gps_time(const gen *g, double u, double v) {
  double strip = floor(u / 180.0);
  int back = ((long)strip) & 1;
  double along = back ? g->t->o.height - v : v;
  return g->t0 + strip * 240.0 + along / 60.0 + (u - strip * 180.0) / 180.0 * 0.005;
}

static uint16_t intensity(const ret *rt, ih_rng *r) {
  double v = 65535.0 * rt->refl * rt->share * 1.7 * (1 + 0.1 * ih_rng_normal(r));
  return (uint16_t)(v < 1 ? 1 : v > 65535 ? 65535 : v);
}

ih_status ih_demo_generate(const ih_demo_terrain *t, const ih_demo_points_options *opts,
                           ih_demo_point_fn fn, void *user, ih_error *err) {
  ih_demo_points_options o;
  if (opts) o = *opts;
  else ih_demo_points_options_default(&o);
  if (!(o.density >= 0.01 && o.density <= 100))
    return ih_fail(err, IH_ERR_ARG, "demo points: density %g is outside 0.01..100 points/m²",
                   o.density);
  if (!(o.ground_noise >= 0 && o.ground_noise <= 1))
    return ih_fail(err, IH_ERR_ARG, "demo points: ground noise %g is outside 0..1 m",
                   o.ground_noise);
  const double W = t->o.width, H = t->o.height;
  gen g = {0};
  g.t = t;
  g.noise = o.ground_noise;
  g.lake_no_returns = o.lake_no_returns;
  g.roof_class = o.unclassified_roofs ? 1 : 6;
  g.reed_margin = o.reed_margin;
  g.t0 = 401000000.0 + (double)(t->o.seed % 100000) * 7.0;
  g.i0 = (long)floor(-TREE_REACH / TREE_CELL) - 1;
  g.ncols = (size_t)((long)floor((W + TREE_REACH) / TREE_CELL) + 1 - g.i0 + 1);
  for (int s = 0; s < TREE_SLOTS; s++) g.slot_j[s] = LONG_MIN;
  long cols = (long)ceil(W), rows = (long)ceil(H);
  g.slots = malloc(TREE_SLOTS * g.ncols * sizeof *g.slots);
  size_t cap = (size_t)(W * o.density * 1.5) + 64;
  ih_point *pts = malloc(cap * sizeof *pts);
  if (!g.slots || !pts) {
    free(g.slots);
    free(pts);
    return ih_fail(err, IH_ERR_NOMEM, "demo points: out of memory");
  }

  /* Calibrate: mean returns per pulse on 40 rows. */
  ret rs[MAX_RET];
  double zg;
  {
    ih_rng cr = {ih_mix64(t->salt_pulse ^ 0x63616c6962ull)};
    uint64_t pulses = 0, returns = 0;
    for (int k = 0; k < 40; k++) {
      double v = (k + ih_rng_uniform(&cr)) * H / 40.0;
      for (int m = 0; m < 60; m++) {
        double u = ih_rng_uniform(&cr) * W;
        returns += (uint64_t)pulse(&g, u, v, &cr, rs, &zg);
        pulses++;
      }
    }
    double mean = returns ? (double)returns / (double)pulses : 1.0;
    o.density /= mean; /* now pulses per m² */
  }
  const double pd = o.density;
  const double pfloor = floor(pd), pfrac = pd - pfloor;

  ih_status st = IH_OK;
  for (long iv = 0; iv < rows && st == IH_OK; iv++) {
    size_t n = 0;
    for (long iu = 0; iu < cols; iu++) {
      ih_rng r = {ih_hash3(t->salt_pulse, iu, iv)};
      int np = (int)pfloor + (ih_rng_uniform(&r) < pfrac);
      for (int k = 0; k < np; k++) {
        double u = iu + ih_rng_uniform(&r), v = iv + ih_rng_uniform(&r);
        if (u >= W || v >= H) continue; /* the last cells stick out */
        int nr = pulse(&g, u, v, &r, rs, &zg);
        double tm = gps_time(&g, u, v);
        if (n + MAX_RET > cap) {
          size_t ncap = cap * 2;
          ih_point *np2 = realloc(pts, ncap * sizeof *pts);
          if (!np2) {
            st = ih_fail(err, IH_ERR_NOMEM, "demo points: out of memory");
            break;
          }
          pts = np2;
          cap = ncap;
        }
        for (int q = 0; q < nr; q++) {
          ih_point *p = &pts[n++];
          memset(p, 0, sizeof *p);
          p->x = u + t->o.x0;
          p->y = v + t->o.y0;
          p->z = rs[q].z;
          p->intensity = intensity(&rs[q], &r);
          p->return_number = (uint8_t)(q + 1);
          p->number_of_returns = (uint8_t)nr;
          p->classification = (uint8_t)rs[q].cls;
          p->gps_time = tm;
        }
      }
      if (st) break;
    }
    if (st == IH_OK && n) st = fn(user, pts, n, err);
    if (st == IH_OK && o.progress.fn && o.progress.fn(o.progress.user, (uint64_t)iv + 1, (uint64_t)rows))
      st = ih_fail(err, IH_ERR_CANCELLED, "demo points: cancelled");
  }
  free(pts);
  free(g.slots);
  return st;
}
