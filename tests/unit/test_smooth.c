/* tests/unit/test_smooth.c: normal-field smoothing (ih_smooth_normals) against closed
 * forms, and the NaN-skipping box mean against a brute-force mean.
 *  - planes of any slope come back unchanged (1e-4 m), up to the grid's edges and around
 *    NaN holes (default mode);
 *  - noise on a plane: the RMS error to the plane falls by at least a factor 3;
 *  - a noise-free roof ridge (sides 53 degrees apart, more than θt) is kept exactly; with
 *    noise its crest drops by less than a tenth of what a Gaussian blur of sigma = 2 cells
 *    takes off a roof (closed form s sigma sqrt(2/pi)); the same for the breaks of slope of a
 *    45-degree scarp (Gaussian: s sigma / sqrt(2 pi));
 *  - NaN cells stay NaN, no other cell becomes NaN;
 *  - threads 1, 2, 3 give identical bytes, in both update modes;
 *  - a tile smoothed with ih_smooth_radius() overlap equals the whole-grid result; a reused
 *    workspace gives the same bytes as fresh memory;
 *  - bad options are refused.
 * With `--run IN OUT filter theta iterations max_diff wbt threads midpoint` it smooths a text grid
 * ("nx ny res" then nx*ny values, row 0 north) for tests/smooth/test_smooth_ref.sh. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/ih_base.h"
#include "check.h"
#include "isohyp/smooth.h"


static uint64_t rng_state = 88172645463325252ull;
static double uniform(void) { /* xorshift64, in [0, 1) */
  rng_state ^= rng_state << 13;
  rng_state ^= rng_state >> 7;
  rng_state ^= rng_state << 17;
  return (rng_state >> 11) * (1.0 / 9007199254740992.0);
}

static int run_file(int argc, char **argv) {
  if (argc != 11) {
    fprintf(stderr, "usage: test_smooth --run IN OUT filter theta iterations max_diff wbt threads "
                    "midpoint\n");
    return 2;
  }
  FILE *f = fopen(argv[2], "r");
  size_t nx, ny;
  double res;
  if (!f || fscanf(f, "%zu %zu %lf", &nx, &ny, &res) != 3) return 1;
  float *in = malloc(nx * ny * sizeof *in), *out = malloc(nx * ny * sizeof *out);
  for (size_t i = 0; i < nx * ny; i++)
    if (fscanf(f, "%f", &in[i]) != 1) return 1;
  fclose(f);
  ih_smooth_options o;
  ih_smooth_options_default(&o);
  o.filter = atoi(argv[4]);
  o.threshold_deg = atof(argv[5]);
  o.iterations = atoi(argv[6]);
  o.max_diff = strtod(argv[7], NULL);
  o.wbt_compat = atoi(argv[8]);
  o.threads = atoi(argv[9]);
  o.midpoint = atoi(argv[10]);
  ih_error err = {0};
  if (ih_smooth_normals(in, nx, ny, res, &o, out, &err)) {
    fprintf(stderr, "%s\n", err.message);
    return 1;
  }
  f = fopen(argv[3], "w");
  for (size_t i = 0; i < nx * ny; i++) fprintf(f, "%.9g\n", out[i]);
  fclose(f);
  free(in);
  free(out);
  return 0;
}

static float *grid(size_t n) { return calloc(n, sizeof(float)); }

static ih_smooth_options opts(int wbt, int threads) {
  ih_smooth_options o;
  ih_smooth_options_default(&o);
  o.wbt_compat = wbt;
  o.threads = threads;
  return o;
}

static void test_planes(void) {
  enum { NX = 60, NY = 47 };
  const double slopes[][2] = {{0, 0}, {0.3, -0.7}, {1.7, 0.4}, {-0.05, 0.02}, {3.0, -2.0}};
  float *z = grid(NX * NY), *s = grid(NX * NY);
  for (size_t q = 0; q < sizeof slopes / sizeof slopes[0]; q++) {
    for (int holes = 0; holes < 2; holes++) {
      for (int r = 0; r < NY; r++)
        for (int c = 0; c < NX; c++) {
          double x = c * 2.0, y = (NY - 1 - r) * 2.0;
          z[r * NX + c] = (float)(50 + slopes[q][0] * x + slopes[q][1] * y);
        }
      if (holes) { /* a hole, a NaN line across the grid, NaN corners */
        for (int r = 10; r < 14; r++)
          for (int c = 20; c < 25; c++) z[r * NX + c] = NAN;
        for (int r = 0; r < NY; r++) z[r * NX + 40] = NAN;
        z[0] = z[NX - 1] = z[NX * NY - 1] = NAN;
        z[(NY - 1) * NX + 1] = NAN;
      }
      ih_smooth_options o = opts(0, 2);
      ih_error err = {0};
      CHECK(ih_smooth_normals(z, NX, NY, 2.0, &o, s, &err) == IH_OK);
      double worst = 0;
      int nan_ok = 1;
      for (int i = 0; i < NX * NY; i++) {
        if (isnan(z[i]) != isnan(s[i])) nan_ok = 0;
        if (!isnan(z[i]) && fabs(s[i] - z[i]) > worst) worst = fabs(s[i] - z[i]);
      }
      CHECK_MSG(worst <= 1e-4, "plane %zu holes %d: moved %g m", q, holes, worst);
      CHECK(nan_ok);
    }
  }
  /* WhiteboxTools' edge rule (missing neighbour = centre value) halves the gradient at the
   * edge, so it bends a sloping plane there: the difference the default mode removes. */
  for (int r = 0; r < NY; r++)
    for (int c = 0; c < NX; c++) z[r * NX + c] = (float)(50 + 0.3 * c * 2.0);
  ih_smooth_options o = opts(1, 1);
  CHECK(ih_smooth_normals(z, NX, NY, 2.0, &o, s, NULL) == IH_OK);
  CHECK(fabs(s[20 * NX + NX - 2] - z[20 * NX + NX - 2]) > 0.01);
  free(z);
  free(s);
}

/* RMS of (s - truth) over valid cells at least `margin` from the edges. */
static double rms(const float *s, const double *truth, int nx, int ny, int margin) {
  double e = 0;
  int n = 0;
  for (int r = margin; r < ny - margin; r++)
    for (int c = margin; c < nx - margin; c++) {
      double d = s[r * nx + c] - truth[r * nx + c];
      e += d * d;
      n++;
    }
  return sqrt(e / n);
}

static void test_noise(void) {
  enum { NX = 80, NY = 70 };
  float *z = grid(NX * NY), *s = grid(NX * NY);
  double *t = malloc(NX * NY * sizeof *t);
  for (int wbt = 0; wbt < 2; wbt++) {
    for (int r = 0; r < NY; r++)
      for (int c = 0; c < NX; c++) {
        t[r * NX + c] = 200 + 0.2 * c - 0.1 * r;
        z[r * NX + c] = (float)(t[r * NX + c] + 0.2 * (uniform() - 0.5)); /* sigma 5.8 cm */
      }
    ih_smooth_options o = opts(wbt, 2);
    CHECK(ih_smooth_normals(z, NX, NY, 1.0, &o, s, NULL) == IH_OK);
    double before = rms(z, t, NX, NY, 0), after = rms(s, t, NX, NY, 0);
    printf("noise on a plane (wbt_compat %d): RMS %.4f -> %.4f m (factor %.2f)\n", wbt, before, after,
           before / after);
    CHECK_MSG(after * 3 < before, "RMS %g -> %g", before, after);
    o.iterations = 10;
    CHECK(ih_smooth_normals(z, NX, NY, 1.0, &o, s, NULL) == IH_OK);
    double after10 = rms(s, t, NX, NY, 0);
    printf("  with 10 iterations: RMS %.4f m (factor %.2f)\n", after10, before / after10);
    if (!wbt) CHECK(after10 < after); /* in WBT's in-place order more passes do not help */
  }
  free(z);
  free(s);
  free(t);
}

/* A roof ridge along the columns (crest at column X0), slope S on both sides, plus noise of
 * amplitude `amp`; a 45-degree scarp (ramp between two flats) along the rows. */
static void test_features(void) {
  enum { NX = 81, NY = 61, X0 = 40 };
  const double S = 0.5, sigma_g = 2.0;
  float *z = grid(NX * NY), *s = grid(NX * NY);
  double *t = malloc(NX * NY * sizeof *t);
  for (int noisy = 0; noisy < 2; noisy++) {
    for (int r = 0; r < NY; r++)
      for (int c = 0; c < NX; c++) {
        t[r * NX + c] = 300 - S * abs(c - X0) + 0.01 * r;
        z[r * NX + c] = (float)(t[r * NX + c] + (noisy ? 0.1 * (uniform() - 0.5) : 0.0));
      }
    ih_smooth_options o = opts(0, 2);
    CHECK(ih_smooth_normals(z, NX, NY, 1.0, &o, s, NULL) == IH_OK);
    double worst = 0, crest_loss = 0;
    int nc = 0;
    for (int r = 15; r < NY - 15; r++) {
      crest_loss += t[r * NX + X0] - s[r * NX + X0];
      nc++;
    }
    crest_loss /= nc;
    for (int i = 0; i < NX * NY; i++) worst = fmax(worst, fabs(s[i] - t[i]));
    double gauss_loss = S * sigma_g * sqrt(2 / IH_PI); /* E|X| for X ~ N(0, sigma^2) */
    if (!noisy) {
      CHECK_MSG(worst <= 1e-4, "noise-free roof moved %g m", worst);
    } else {
      printf("roof ridge with noise: mean crest loss %.4f m; Gaussian blur sigma=2 cells: %.3f m\n",
             crest_loss, gauss_loss);
      CHECK(fabs(crest_loss) < 0.1 * gauss_loss);
      CHECK(rms(s, t, NX, NY, 0) < rms(z, t, NX, NY, 0) / 2);
    }
  }
  /* the scarp: flat at 10 m north of row 20, a 45-degree bank down to 0 m at row 30 */
  for (int noisy = 0; noisy < 2; noisy++) {
    for (int r = 0; r < NY; r++)
      for (int c = 0; c < NX; c++) {
        double v = r <= 20 ? 10.0 : r >= 30 ? 0.0 : 10.0 - (r - 20);
        t[r * NX + c] = v;
        z[r * NX + c] = (float)(v + (noisy ? 0.1 * (uniform() - 0.5) : 0.0));
      }
    ih_smooth_options o = opts(0, 1);
    CHECK(ih_smooth_normals(z, NX, NY, 1.0, &o, s, NULL) == IH_OK);
    double top = 0, foot = 0, worst = 0;
    for (int c = 15; c < NX - 15; c++) {
      top += t[20 * NX + c] - s[20 * NX + c];
      foot += s[30 * NX + c] - t[30 * NX + c];
    }
    top /= NX - 30;
    foot /= NX - 30;
    for (int i = 0; i < NX * NY; i++) worst = fmax(worst, fabs(s[i] - t[i]));
    double gauss = 1.0 * sigma_g / sqrt(2 * IH_PI);
    if (!noisy) {
      CHECK_MSG(worst <= 1e-4, "noise-free scarp moved %g m", worst);
    } else {
      printf("45-degree scarp with noise: top edge lowered %.4f m, foot raised %.4f m; Gaussian "
             "sigma=2 cells: %.3f m\n", top, foot, gauss);
      CHECK(fabs(top) < 0.1 * gauss && fabs(foot) < 0.1 * gauss);
    }
  }
  /* a smooth knoll (Gaussian hill, 2 m high, sigma 6 cells; neighbouring normals within
   * θt). Against the closed-form peak loss of a Gaussian blur of sigma 2 cells,
   * A (1 - sh^2 / (sh^2 + sg^2)) = 0.2 m, the change is small, but WhiteboxTools' update
   * raises the top, by more than the tangent-plane bias kappa d^2 / 2 (kappa = A / sh^2,
   * d = 1) and more with every iteration; the midpoint update removes the bias and the growth. */
  {
    const double A = 2.0, sh = 6.0;
    for (int r = 0; r < NY; r++)
      for (int c = 0; c < NX; c++) {
        double dx = c - 40, dy = r - 30;
        z[r * NX + c] = (float)(50 + A * exp(-(dx * dx + dy * dy) / (2 * sh * sh)));
      }
    double gauss = A * (1 - sh * sh / (sh * sh + sigma_g * sigma_g)), kappa = A / (sh * sh);
    double wbt_rise[2] = {0, 0};
    for (int mid = 0; mid < 2; mid++) {
      ih_smooth_options o = opts(0, 2);
      o.midpoint = mid;
      double rise[2];
      for (int q = 0; q < 2; q++) {
        o.iterations = q ? 4 : 1;
        CHECK(ih_smooth_normals(z, NX, NY, 1.0, &o, s, NULL) == IH_OK);
        rise[q] = s[30 * NX + 40] - z[30 * NX + 40];
      }
      printf("smooth knoll 2 m, sigma 6 cells, %s update: top raised %.4f m (1 iteration), %.4f m "
             "(4); Gaussian blur sigma=2 cells lowers it %.3f m; kappa/2 = %.4f m\n",
             mid ? "midpoint" : "WhiteboxTools", rise[0], rise[1], gauss, kappa / 2);
      if (!mid) {
        CHECK(rise[0] > kappa / 2);
        CHECK(rise[1] > 1.5 * rise[0] && rise[1] < gauss);
        wbt_rise[0] = rise[0];
        wbt_rise[1] = rise[1];
      } else {
        CHECK(fabs(rise[0]) < 0.5 * wbt_rise[0] && fabs(rise[1]) < 0.2 * wbt_rise[1]);
        CHECK(fabs(rise[1] - rise[0]) < 0.005);
      }
    }
  }
  free(z);
  free(s);
  free(t);
}

static void terrain(float *z, int nx, int ny) {
  for (int r = 0; r < ny; r++)
    for (int c = 0; c < nx; c++)
      z[r * nx + c] = (float)(120 + 3 * sin(c * 0.11) * cos(r * 0.07) - 0.5 * fabs(c - 0.4 * nx) +
                              (r > ny / 2 ? 1.5 : 0) + 0.3 * (uniform() - 0.5));
}

static void test_nan_threads_tiles(void) {
  enum { NX = 97, NY = 83 };
  float *z = grid(NX * NY), *s1 = grid(NX * NY), *s2 = grid(NX * NY), *s3 = grid(NX * NY);
  terrain(z, NX, NY);
  for (int r = 30; r < 36; r++)
    for (int c = 50; c < 53; c++) z[r * NX + c] = NAN;
  for (int c = 0; c < NX; c += 3) z[c] = NAN;
  z[5 * NX + 5] = NAN;
  for (int wbt = 0; wbt < 2; wbt++) {
    ih_smooth_options o = opts(wbt, 1);
    CHECK(ih_smooth_normals(z, NX, NY, 1.0, &o, s1, NULL) == IH_OK);
    o.threads = 2;
    CHECK(ih_smooth_normals(z, NX, NY, 1.0, &o, s2, NULL) == IH_OK);
    o.threads = 3;
    CHECK(ih_smooth_normals(z, NX, NY, 1.0, &o, s3, NULL) == IH_OK);
    CHECK(memcmp(s1, s2, sizeof(float) * NX * NY) == 0);
    CHECK(memcmp(s1, s3, sizeof(float) * NX * NY) == 0);
    int nan_same = 1, changed = 0;
    for (int i = 0; i < NX * NY; i++) {
      if (isnan(z[i]) != isnan(s1[i])) nan_same = 0;
      if (!isnan(z[i]) && s1[i] != z[i]) changed++;
    }
    CHECK(nan_same);
    CHECK(changed > NX * NY / 2);
  }
  /* a workspace kept across calls (large grid, then a smaller one, then large again) gives
   * the same bytes as fresh memory */
  {
    ih_smooth_workspace *ws = ih_smooth_workspace_new();
    CHECK(ws != NULL);
    ih_smooth_options o = opts(0, 2);
    CHECK(ih_smooth_normals(z, NX, NY, 1.0, &o, s1, NULL) == IH_OK);
    CHECK(ih_smooth_normals_ws(ws, z, NX, NY, 1.0, &o, s2, NULL) == IH_OK);
    CHECK(memcmp(s1, s2, sizeof(float) * NX * NY) == 0);
    CHECK(ih_smooth_normals(z, 40, 30, 1.0, &o, s1, NULL) == IH_OK);
    CHECK(ih_smooth_normals_ws(ws, z, 40, 30, 1.0, &o, s2, NULL) == IH_OK);
    CHECK(memcmp(s1, s2, sizeof(float) * 40 * 30) == 0);
    o.filter = 5;
    CHECK(ih_smooth_normals(z, NX, NY, 1.0, &o, s1, NULL) == IH_OK);
    CHECK(ih_smooth_normals_ws(ws, z, NX, NY, 1.0, &o, s2, NULL) == IH_OK);
    CHECK(memcmp(s1, s2, sizeof(float) * NX * NY) == 0);
    CHECK(ih_smooth_normals_ws(NULL, z, NX, NY, 1.0, &o, s2, NULL) == IH_ERR_ARG);
    ih_smooth_workspace_free(ws);
    ih_smooth_workspace_free(NULL);
  }
  /* tiles: a window with the radius of influence around its core reproduces the whole grid */
  ih_smooth_options o = opts(0, 1);
  CHECK(ih_smooth_normals(z, NX, NY, 1.0, &o, s1, NULL) == IH_OK);
  const int R = ih_smooth_radius(&o);
  CHECK(R == 15 / 2 + 1 + 3);
  const int c0 = 30, r0 = 20, cw = 30, rw = 25; /* core, holding the NaN hole */
  const int tw = cw + 2 * R, th = rw + 2 * R;
  float *tile = grid(tw * th), *ts = grid(tw * th);
  for (int r = 0; r < th; r++)
    for (int c = 0; c < tw; c++) tile[r * tw + c] = z[(r0 - R + r) * NX + (c0 - R + c)];
  CHECK(ih_smooth_normals(tile, tw, th, 1.0, &o, ts, NULL) == IH_OK);
  int same = 1;
  for (int r = 0; r < rw; r++)
    for (int c = 0; c < cw; c++) {
      float a = ts[(r + R) * tw + c + R], b = s1[(r0 + r) * NX + c0 + c];
      if (!(a == b || (isnan(a) && isnan(b)))) same = 0;
    }
  CHECK(same);
  free(tile);
  free(ts);
  free(z);
  free(s1);
  free(s2);
  free(s3);
}

static void test_args(void) {
  float z[16] = {0}, s[16];
  ih_smooth_options o;
  ih_smooth_options_default(&o);
  CHECK(o.filter == 15 && o.threshold_deg == 15.0 && o.iterations == 3 && isinf(o.max_diff));
  ih_error err = {0};
  CHECK(ih_smooth_normals(z, 4, 4, 1.0, NULL, s, &err) == IH_OK);
  o.filter = 4;
  CHECK(ih_smooth_normals(z, 4, 4, 1.0, &o, s, &err) == IH_ERR_ARG);
  CHECK(strstr(err.message, "filter") != NULL);
  ih_smooth_options_default(&o);
  o.threshold_deg = 0;
  CHECK(ih_smooth_normals(z, 4, 4, 1.0, &o, s, &err) == IH_ERR_ARG);
  ih_smooth_options_default(&o);
  o.iterations = -1;
  CHECK(ih_smooth_normals(z, 4, 4, 1.0, &o, s, &err) == IH_ERR_ARG);
  ih_smooth_options_default(&o);
  o.max_diff = 0;
  CHECK(ih_smooth_normals(z, 4, 4, 1.0, &o, s, &err) == IH_ERR_ARG);
  CHECK(ih_smooth_normals(z, 4, 4, 0.0, NULL, s, &err) == IH_ERR_ARG);
  CHECK(ih_smooth_normals(z, 4, 4, NAN, NULL, s, &err) == IH_ERR_ARG);
  CHECK(ih_smooth_normals(z, 4, 4, 1.0, NULL, z + 2, &err) == IH_ERR_ARG);
  CHECK(ih_smooth_normals(z, 0, 4, 1.0, NULL, s, &err) == IH_ERR_ARG);
  /* iterations 0: a copy; 1 x N and N x 1 grids work */
  for (int i = 0; i < 16; i++) z[i] = (float)(i * i % 7);
  ih_smooth_options_default(&o);
  o.iterations = 0;
  CHECK(ih_smooth_normals(z, 4, 4, 1.0, &o, s, &err) == IH_OK && memcmp(z, s, sizeof z) == 0);
  CHECK(ih_smooth_radius(&o) == 0);
  CHECK(ih_smooth_normals(z, 16, 1, 1.0, NULL, s, &err) == IH_OK);
  CHECK(ih_smooth_normals(z, 1, 16, 1.0, NULL, s, &err) == IH_OK);
  CHECK(ih_smooth_normals(z, 1, 1, 1.0, NULL, s, &err) == IH_OK && s[0] == z[0]);
}

static void test_box_mean(void) {
  enum { NX = 23, NY = 17 };
  float z[NX * NY], m[NX * NY];
  for (int i = 0; i < NX * NY; i++) z[i] = uniform() < 0.15 ? NAN : (float)(uniform() * 100 - 50);
  for (int i = 0; i < NX; i++) z[3 * NX + i] = NAN; /* a NaN row */
  const int radii[] = {0, 1, 2, 5, 30};
  for (size_t q = 0; q < sizeof radii / sizeof radii[0]; q++) {
    int R = radii[q];
    for (int threads = 1; threads <= 2; threads++) {
      CHECK(ih_box_mean(z, NX, NY, R, m, threads, NULL) == IH_OK);
      int ok = 1;
      for (int r = 0; r < NY; r++)
        for (int c = 0; c < NX; c++) {
          double s = 0;
          int n = 0;
          for (int rr = r - R; rr <= r + R; rr++)
            for (int cc = c - R; cc <= c + R; cc++) {
              if (rr < 0 || rr >= NY || cc < 0 || cc >= NX || isnan(z[rr * NX + cc])) continue;
              s += z[rr * NX + cc];
              n++;
            }
          float got = m[r * NX + c];
          if (isnan(z[r * NX + c])) {
            if (!isnan(got)) ok = 0;
          } else if (!(n > 0 && fabs(got - s / n) <= 1e-4)) {
            ok = 0;
          }
        }
      CHECK_MSG(ok, "box mean radius %d", R);
    }
  }
  float w[NX * NY];
  memcpy(w, z, sizeof z);
  CHECK(ih_box_mean(z, NX, NY, 2, m, 1, NULL) == IH_OK);
  CHECK(ih_box_mean(w, NX, NY, 2, w, 2, NULL) == IH_OK); /* in place */
  CHECK(memcmp(w, m, sizeof w) == 0);
  CHECK(ih_box_mean(z, NX, NY, -1, m, 1, NULL) == IH_ERR_ARG);
}

int main(int argc, char **argv) {
  if (argc > 1 && !strcmp(argv[1], "--run")) return run_file(argc, argv);
  test_planes();
  test_noise();
  test_features();
  test_nan_threads_tiles();
  test_args();
  test_box_mean();
  return check_summary();
}
