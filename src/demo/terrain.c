/* src/demo/terrain.c: the synthetic orienteering terrain of isohyp/demo.h: its layout
 * (drawn once from the seed) and its closed-form height function.
 *
 * Height at local (u, v) = (x - x0, y - y0):
 *   base   = base_z + regional slope + side slopes rising from the valley axis
 *            (3–5 %, a hyperbola with a 2σ-wide bottom)
 *            + sum over 5 octaves of 7 m · 0.5^o · noise(2^o/300 m)
 *   valley : base is blended towards a floor that falls linearly along the valley axis,
 *            weight exp(-d²/2σ²) with d the distance across the meandering axis; then a
 *            stream channel 0.8 m deep, σ 1.2 m, is cut along the axis
 *   + ridge (Gaussian cross-section, crest height varying ±25 % along it, rounded ends)
 *   + knolls and depressions (anisotropic Gaussians), a lake basin (1 - r²)²
 *   + micro-relief (two octaves, 4 m and 2 m, 0.12 and 0.06 m)
 *   + planted cliffs and boulders (src/demo/plant_relief.c), clear of the rest.
 * The lake's water level is the lowest bed height on the ring r = 0.8 of the basin
 * minus 0.25 m, so the water is enclosed by construction; the basin is deepened until
 * its centre lies at least 1.5 m under water. Feature placement is rejection sampling
 * on the extent, each feature clear of the valley, the lake, the ridge and the others.
 * Written here: a terrain with known features and a known truth is what the tests of
 * the DEM and contour stages need, and no library provides one.
 */
#include <stdlib.h>
#include <string.h>

#include "base/ih_base.h"
#include "demo/terrain_internal.h"

void ih_demo_terrain_options_default(ih_demo_terrain_options *o) {
  memset(o, 0, sizeof *o);
  o->seed = 1;
  o->x0 = 500000.0;
  o->y0 = 6400000.0;
  o->width = o->height = 400.0;
  o->base_z = 150.0;
  o->epsg = 3006;          /* SWEREF99 TM */
  o->vertical_epsg = 5613; /* RH2000 height */
}

static double clampd(double x, double a, double b) { return x < a ? a : x > b ? b : x; }

/* d: the distance across the valley axis (the base rises away from it). */
static double base_local(const ih_demo_terrain *t, double u, double v, double d) {
  double z = t->o.base_z + t->slope_u * (u - t->cu) + t->slope_v * (v - t->cv);
  double s = 2 * t->v_sigma;
  z += t->v_side * (sqrt(d * d + s * s) - s);
  double amp = 7.0, f = 1.0 / 300.0;
  for (int o = 0; o < 5; o++, amp *= 0.5, f *= 2.0)
    z += amp * ih_demo_noise(t, u * f, v * f, t->salt_base + (uint64_t)o);
  return z;
}

static double bumps_local(const ih_demo_terrain *t, double u, double v) {
  double z = 0;
  for (size_t i = 0; i < t->n_bumps; i++) {
    const ih_demo_bump *b = &t->bumps[i];
    double du = u - b->u, dv = v - b->v;
    if (fabs(du) > b->reach || fabs(dv) > b->reach) continue;
    double a = du * b->ca + dv * b->sa, c = -du * b->sa + dv * b->ca;
    z += b->amp * exp(-(a * a * b->ka + c * c * b->kb));
  }
  return z;
}

/* Normalised basin radius (1 at the basin's edge). */
static double lake_r(const ih_demo_terrain *t, double u, double v) {
  double du = u - t->l_u, dv = v - t->l_v;
  double a = du * t->l_cos + dv * t->l_sin, b = (-du * t->l_sin + dv * t->l_cos) * t->l_aspect;
  return sqrt(a * a + b * b) / t->l_R;
}

double ih__demo_ground_local(const ih_demo_terrain *t, double u, double v) {
  double a, d;
  ih_demo_valley_frame(t, u, v, &a, &d);
  double z = base_local(t, u, v, d);
  double w = exp(-d * d / (2 * t->v_sigma * t->v_sigma));
  double floor_z = t->v_floor_mid + t->v_floor_grad * a;
  z += w * (floor_z - z);
  z -= t->c_depth * exp(-d * d / (2 * t->c_sigma * t->c_sigma));
  if (t->has_ridge) {
    double du = u - t->r_u, dv = v - t->r_v;
    double ra = du * t->r_cos + dv * t->r_sin, rb = -du * t->r_sin + dv * t->r_cos;
    double beyond = fabs(ra) - t->r_half;
    if (beyond < 0) beyond = 0;
    double dd = rb * rb + beyond * beyond;
    if (dd < 25 * t->r_sigma * t->r_sigma) {
      double crest = t->r_height * (1.0 + 0.25 * sin(IH_PI * ra / t->r_half + t->r_phase));
      z += crest * exp(-dd / (2 * t->r_sigma * t->r_sigma));
    }
  }
  if (t->has_lake) {
    double r = lake_r(t, u, v);
    if (r < 1.0) z -= t->l_depth * (1 - r * r) * (1 - r * r);
  }
  z += bumps_local(t, u, v);
  z += ih__demo_relief_local(t, u, v);
  z += 0.12 * ih_demo_noise(t, u * 0.25, v * 0.25, t->salt_micro) +
       0.06 * ih_demo_noise(t, u * 0.5, v * 0.5, t->salt_micro + 1);
  return z;
}

int ih__demo_water_local(const ih_demo_terrain *t, double u, double v, double ground) {
  return t->has_lake && ground < t->l_level && lake_r(t, u, v) < IH_DEMO_LAKE_WATER_R;
}

double ih_demo_terrain_ground(const ih_demo_terrain *t, double x, double y) {
  return ih__demo_ground_local(t, x - t->o.x0, y - t->o.y0);
}

double ih_demo_terrain_height(const ih_demo_terrain *t, double x, double y) {
  double u = x - t->o.x0, v = y - t->o.y0;
  double z = ih__demo_ground_local(t, u, v);
  return ih__demo_water_local(t, u, v, z) ? t->l_level : z;
}

int ih_demo_terrain_is_water(const ih_demo_terrain *t, double x, double y) {
  double u = x - t->o.x0, v = y - t->o.y0;
  return ih__demo_water_local(t, u, v, ih__demo_ground_local(t, u, v));
}

int ih_demo_terrain_is_shallow(const ih_demo_terrain *t, double x, double y) {
  double u = x - t->o.x0, v = y - t->o.y0, z = ih__demo_ground_local(t, u, v);
  return ih__demo_water_local(t, u, v, z) && t->l_level - z < IH_DEMO_SHALLOW_DEPTH;
}

const ih_demo_terrain_options *ih_demo_terrain_get_options(const ih_demo_terrain *t) {
  return &t->o;
}

size_t ih_demo_terrain_features(const ih_demo_terrain *t, const ih_demo_feature **out) {
  *out = t->features;
  return t->n_features;
}

void ih_demo_terrain_free(ih_demo_terrain *t) {
  if (!t) return;
  free(t->bumps);
  free(t->features);
  ih__demo_relief_free(t);
  free(t);
}

/* ---- layout ---- */

static double valley_dist(const ih_demo_terrain *t, double u, double v) {
  double a, d;
  ih_demo_valley_frame(t, u, v, &a, &d);
  return fabs(d);
}

static int inside(const ih_demo_terrain *t, double u, double v, double margin) {
  return u >= margin && v >= margin && u <= t->o.width - margin && v <= t->o.height - margin;
}

/* Draw a point of the extent at least `margin` from its edges. */
static void draw_point(const ih_demo_terrain *t, ih_rng *r, double margin, double *u, double *v) {
  double mu = fmin(margin, 0.45 * t->o.width), mv = fmin(margin, 0.45 * t->o.height);
  *u = ih_rng_range(r, mu, t->o.width - mu);
  *v = ih_rng_range(r, mv, t->o.height - mv);
}

static void add_feature(ih_demo_terrain *t, ih_demo_feature_kind kind, double u, double v,
                        double amp, double sa, double sb, double angle) {
  ih_demo_feature *f = &t->features[t->n_features++];
  f->kind = kind;
  f->x = u + t->o.x0;
  f->y = v + t->o.y0;
  f->amplitude = amp;
  f->sigma_a = sa;
  f->sigma_b = sb;
  f->angle = angle;
}

static void place_lake(ih_demo_terrain *t, ih_rng *r, int side) {
  t->l_R = clampd(0.11 * t->S, 10.0, 60.0);
  t->l_aspect = ih_rng_range(r, 1.1, 1.5);
  double ang = ih_rng_range(r, 0, IH_PI);
  t->l_cos = cos(ang);
  t->l_sin = sin(ang);
  for (int k = 0; k < 400; k++) {
    double u, v;
    draw_point(t, r, t->l_R + 5, &u, &v);
    double a, d;
    ih_demo_valley_frame(t, u, v, &a, &d);
    if (d * side < 0 || fabs(d) < 2.5 * t->v_sigma + t->l_R) continue;
    if (!inside(t, u, v, t->l_R + 5)) continue;
    t->l_u = u, t->l_v = v, t->has_lake = 1;
    return;
  }
}

/* Water level and basin depth, once everything else is in place. */
static void fill_lake(ih_demo_terrain *t) {
  if (!t->has_lake) return;
  t->l_depth = 3.0;
  for (int iter = 0; iter < 8; iter++) {
    double ring_min = INFINITY;
    for (int k = 0; k < 180; k++) {
      double ang = 2 * IH_PI * k / 180.0;
      double a = IH_DEMO_LAKE_WATER_R * t->l_R * cos(ang);
      double b = IH_DEMO_LAKE_WATER_R * t->l_R / t->l_aspect * sin(ang);
      double u = t->l_u + a * t->l_cos - b * t->l_sin, v = t->l_v + a * t->l_sin + b * t->l_cos;
      double z = ih__demo_ground_local(t, u, v);
      if (z < ring_min) ring_min = z;
    }
    t->l_level = ring_min - 0.25;
    double zc = ih__demo_ground_local(t, t->l_u, t->l_v);
    double short_of = zc - (t->l_level - 1.5);
    if (short_of <= 0) return;
    /* deepening by δ lowers the centre by δ and the ring by (1 - 0.8²)² δ */
    double ring_share = (1 - 0.64) * (1 - 0.64);
    t->l_depth += short_of / (1 - ring_share) + 0.1;
  }
}

static void place_ridge(ih_demo_terrain *t, ih_rng *r, int side) {
  t->r_sigma = clampd(0.05 * t->S, 5.0, 22.0);
  t->r_half = 0.22 * t->S;
  t->r_height = ih_rng_range(r, 6.0, 9.0);
  t->r_phase = ih_rng_range(r, 0, 2 * IH_PI);
  for (int k = 0; k < 400; k++) {
    double ang = atan2(t->v_sin, t->v_cos) + ih_rng_range(r, -0.3, 0.3);
    double u, v;
    draw_point(t, r, 2 * t->r_sigma, &u, &v);
    double c = cos(ang), s = sin(ang);
    double e[2][2] = {{u - t->r_half * c, v - t->r_half * s}, {u + t->r_half * c, v + t->r_half * s}};
    int ok = 1;
    for (int i = 0; i <= 8 && ok; i++) { /* the crest line: inside, clear of the valley */
      double f = i / 8.0, pu = e[0][0] + f * (e[1][0] - e[0][0]), pv = e[0][1] + f * (e[1][1] - e[0][1]);
      double a, d;
      ih_demo_valley_frame(t, pu, pv, &a, &d);
      if (!inside(t, pu, pv, t->r_sigma) || d * side < 0 || fabs(d) < 2.5 * (t->v_sigma + t->r_sigma))
        ok = 0;
      if (t->has_lake && hypot(pu - t->l_u, pv - t->l_v) < t->l_R + 2.5 * t->r_sigma) ok = 0;
    }
    if (!ok) continue;
    t->r_u = u, t->r_v = v, t->r_cos = c, t->r_sin = s, t->has_ridge = 1;
    return;
  }
}

/* Knolls (amp > 0) or depressions (amp < 0): n of them, heights [h0, h1], widths [w0, w1]. */
static void place_bumps(ih_demo_terrain *t, ih_rng *r, size_t n, double h0, double h1, double w0,
                        double w1, double sign) {
  for (size_t placed = 0, tries = 0; placed < n && tries < 400 * n; tries++) {
    double width = ih_rng_range(r, w0, w1), h = ih_rng_range(r, h0, h1);
    int elongated = ih_rng_uniform(r) < 0.4;
    double aspect = elongated ? ih_rng_range(r, 1.6, 2.6) : ih_rng_range(r, 1.0, 1.2);
    double sb = width / 4.3, sa = sb * aspect; /* visible to ~10 % of h: 4.3 σ across */
    double ang = ih_rng_range(r, 0, IH_PI);
    double u, v;
    draw_point(t, r, 3 * sa + 2, &u, &v);
    if (valley_dist(t, u, v) < 1.6 * t->v_sigma + 2 * sa) continue;
    if (t->has_lake && hypot(u - t->l_u, v - t->l_v) < t->l_R + 2 * sa + 5) continue;
    if (t->has_ridge) { /* off the ridge's crest and upper flanks: each its own feature */
      double du = u - t->r_u, dv = v - t->r_v;
      double ra = fabs(du * t->r_cos + dv * t->r_sin) - t->r_half, rb = -du * t->r_sin + dv * t->r_cos;
      if (hypot(ra > 0 ? ra : 0, rb) < 1.5 * t->r_sigma + 2 * sa) continue;
    }
    int clash = 0;
    for (size_t i = 0; i < t->n_bumps && !clash; i++) {
      const ih_demo_bump *b = &t->bumps[i];
      if (hypot(u - b->u, v - b->v) < 2.5 * (sa + b->reach / 4.0) + 6) clash = 1;
    }
    if (clash) continue;
    ih_demo_bump *b = &t->bumps[t->n_bumps++];
    b->u = u, b->v = v, b->amp = sign * h, b->ca = cos(ang), b->sa = sin(ang);
    b->ka = 1.0 / (2 * sa * sa), b->kb = 1.0 / (2 * sb * sb), b->reach = 4.0 * sa;
    add_feature(t, sign > 0 ? IH_DEMO_KNOLL : IH_DEMO_DEPRESSION, u, v, sign * h, sa, sb, ang);
    placed++;
  }
}

ih_status ih_demo_terrain_new(const ih_demo_terrain_options *opts, ih_demo_terrain **out,
                              ih_error *err) {
  *out = NULL;
  ih_demo_terrain_options o;
  if (opts) o = *opts;
  else ih_demo_terrain_options_default(&o);
  if (!(o.width >= 20 && o.width <= 20000 && o.height >= 20 && o.height <= 20000))
    return ih_fail(err, IH_ERR_ARG, "demo terrain: extent %g m × %g m is outside 20..20000 m",
                   o.width, o.height);
  if (!isfinite(o.x0) || !isfinite(o.y0) || !isfinite(o.base_z) || fabs(o.base_z) > 9000)
    return ih_fail(err, IH_ERR_ARG, "demo terrain: corner (%g, %g) or base height %g unusable",
                   o.x0, o.y0, o.base_z);
  ih_demo_terrain *t = calloc(1, sizeof *t);
  if (!t) return ih_fail(err, IH_ERR_NOMEM, "demo terrain: out of memory");
  t->o = o;
  for (int i = 0; i < IH_DEMO_GRADS; i++) {
    double a = 2 * IH_PI * (i + 0.5) / IH_DEMO_GRADS;
    t->gx[i] = cos(a);
    t->gy[i] = sin(a);
  }
  uint64_t s = ih_mix64(o.seed ^ 0x6973686f6879702eull); /* "isohyp." */
  t->salt_base = ih_mix64(s + 1);
  t->salt_micro = ih_mix64(s + 2);
  t->salt_forest = ih_mix64(s + 3);
  t->salt_shrub = ih_mix64(s + 4);
  t->salt_tree = ih_mix64(s + 5);
  t->salt_pulse = ih_mix64(s + 6);
  ih_rng r = {ih_mix64(s + 7)};

  t->cu = o.width / 2;
  t->cv = o.height / 2;
  t->S = fmin(o.width, o.height);
  double area = o.width * o.height;
  size_t n_knolls = (size_t)fmax(3, nearbyint(14 * area / 160000.0));
  size_t n_deps = (size_t)fmax(2, nearbyint(3 * area / 160000.0));
  t->bumps = calloc(n_knolls + n_deps, sizeof *t->bumps);
  t->features = calloc(n_knolls + n_deps + 3, sizeof *t->features);
  if (!t->bumps || !t->features) {
    ih_demo_terrain_free(t);
    return ih_fail(err, IH_ERR_NOMEM, "demo terrain: out of memory for %zu features",
                   n_knolls + n_deps);
  }

  /* Valley axis through the centre; the regional slope falls along it. */
  double vang = ih_rng_range(&r, 0, IH_PI);
  t->v_cos = cos(vang);
  t->v_sin = sin(vang);
  double fall = ih_rng_range(&r, 0.012, 0.025) * (ih_rng_uniform(&r) < 0.5 ? -1 : 1);
  double cross = ih_rng_range(&r, -0.008, 0.008);
  t->slope_u = fall * t->v_cos - cross * t->v_sin;
  t->slope_v = fall * t->v_sin + cross * t->v_cos;
  t->v_amp = 0.06 * t->S;
  t->v_k = 2 * IH_PI / (0.7 * t->S) * ih_rng_range(&r, 0.8, 1.2);
  t->v_phase = ih_rng_range(&r, 0, 2 * IH_PI);
  t->v_sigma = clampd(0.06 * t->S, 6.0, 30.0);
  t->v_depth = ih_rng_range(&r, 4.0, 7.0);
  t->v_side = ih_rng_range(&r, 0.03, 0.05);
  t->c_depth = 0.8;
  t->c_sigma = 1.2;
  {
    double half = 0.5 * hypot(o.width, o.height);
    double ends[2];
    for (int k = 0; k < 2; k++) {
      double a = k ? half : -half, b = t->v_amp * sin(t->v_k * a + t->v_phase);
      ends[k] = base_local(t, t->cu + a * t->v_cos - b * t->v_sin, t->cv + a * t->v_sin + b * t->v_cos, 0);
    }
    double g = (ends[1] - ends[0]) / (2 * half);
    if (fabs(g) < 0.008) g = g < 0 ? -0.008 : 0.008;
    t->v_floor_grad = g;
    t->v_floor_mid = 0.5 * (ends[0] + ends[1]) - t->v_depth;
  }
  add_feature(t, IH_DEMO_VALLEY, t->cu, t->cv, t->v_depth, 0.5 * hypot(o.width, o.height),
              t->v_sigma, vang);

  int side = ih_rng_uniform(&r) < 0.5 ? -1 : 1; /* the lake one side, the ridge the other */
  place_lake(t, &r, side);
  place_ridge(t, &r, -side);
  if (t->has_ridge)
    add_feature(t, IH_DEMO_RIDGE, t->r_u, t->r_v, t->r_height, t->r_half, t->r_sigma,
                atan2(t->r_sin, t->r_cos));
  place_bumps(t, &r, n_knolls, 1.0, 3.0, 5.0, 15.0, +1);
  place_bumps(t, &r, n_deps, 1.0, 2.0, 6.0, 12.0, -1);
  if (ih__demo_plant_relief(t)) {
    ih_demo_terrain_free(t);
    return ih_fail(err, IH_ERR_NOMEM, "demo terrain: out of memory for the planted relief");
  }
  fill_lake(t); /* after the bumps: they are kept clear of it, but the level uses the ground */
  if (t->has_lake)
    add_feature(t, IH_DEMO_LAKE, t->l_u, t->l_v, t->l_level, IH_DEMO_LAKE_WATER_R * t->l_R,
                IH_DEMO_LAKE_WATER_R * t->l_R / t->l_aspect, atan2(t->l_sin, t->l_cos));
  *out = t;
  return IH_OK;
}
