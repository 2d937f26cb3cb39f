/* src/cli/cmd_score.c: `isohyp score DEM [CONTOURS]`: the contour-quality score S_λ of
 * thesis eq. 3.1 (isohyp/score.h) of a contour file against a DEM, or of the DEM's own
 * isolines; mse, energy and S as text or one JSON object; optionally a PNG of the
 * re-interpolation error over a hillshade. */
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "isohyp/contour.h"
#include "isohyp/raster.h"
#include "isohyp/score.h"

static void help(void) {
  printf("Usage: isohyp score DEM [CONTOURS] [--interval 5] [--base 0] [--lambda 0.01]\n"
         "                    [--min-slope S] [--simplify 0.1] [--knoll-max 160]\n"
         "                    [--saddle mean|fixed] [--exact]\n"
         "                    [--json] [--lines] [--error-png FILE.png] [--clip M] [--band 1]\n\n"
         "The contour-quality score S = ||T - I(C)||^2 / N^2 + lambda * sum F(c) of the\n"
         "thesis (eq. 3.1): T the DEM, I(C) Sibson's Z1 re-interpolation of the contours\n"
         "(gradients across the lines, eq. 3.3), F the bending energy per length of a line.\n"
         "Without CONTOURS, C is the DEM's own isolines (marching squares + RDP).\n"
         "CONTOURS is any vector file OGR reads (GeoJSON, DXF, Shapefile, GeoPackage), in the\n"
         "DEM's CRS, or an OpenOrienteering Mapper .omap/.xmap (symbols 101, 102, 103, taken\n"
         "back to the ground through its georeferencing); the level of a line comes from a field level/elev/elevation/z, else its\n"
         "Z, else the DEM along it snapped to the interval; a line whose field \"higher\" says\n"
         "\"right\" or \"left\" (isohyp's own files say \"right\") keeps that direction, the\n"
         "others are turned so that the DEM's higher side is on their right; all are\n"
         "clipped to the DEM.\n\n"
         "  --interval M     contour interval (default 5); also snaps levels taken from the DEM\n"
         "  --base M         levels are BASE + k*INTERVAL (default 0)\n"
         "  --lambda L       weight of the energy term (default 0.01)\n"
         "  --min-slope S    smallest gradient at a contour vertex, z per map unit\n"
         "                   (default interval / 50 m)\n"
         "  --simplify EPS   RDP tolerance applied to the contours, also to CONTOURS; lines\n"
         "                   smaller than EPS are then dropped (default 0.1; 0 keeps them\n"
         "                   as they are)\n"
         "  --knoll-max A    rings enclosing at most A (map units^2) are dots, as the map\n"
         "                   draws them: they carry no energy (default 160, the map's\n"
         "                   --knoll-max; 0: every ring bends)\n"
         "  --saddle RULE    marching-squares saddles: mean (default) or fixed\n"
         "  --exact          natural neighbours with exact predicates at every cell (slow;\n"
         "                   the default evaluation gives the same values to rounding)\n"
         "  --json           one JSON object: mse, energy, lambda_energy, S, lambda,\n"
         "                   interval, ..., and \"honesty\": the share of contour vertices\n"
         "                   whose level is off the DEM under them (bilinear) by\n"
         "                   > interval/4 and > interval/2, the median and the largest\n"
         "                   |DEM - level|\n"
         "  --lines          each line's level, length, vertices, F and share of lambda *\n"
         "                   energy, the heaviest first (JSON: the array \"by_line\")\n"
         "  --error-png F    write T - I as a PNG (blue: I above T, red: below) over a hillshade\n"
         "  --clip M         |T - I| that saturates the PNG's colours (default: 99th percentile)\n"
         "  --band N         raster band of the DEM (default 1)\n"
         "  --memory MIB     memory budget; a DEM that needs more is refused before any work\n"
         "                   (default: half of the physical memory)\n"
         "  -h, --help       this help\n");
}

/* The lines of C by their energy term F (ih_polyline_energy, the heaviest first), with
 * their share of lambda * energy (F / energy): as the JSON member "by_line" (json), or as
 * a text table. */
static int cmp_weight(const void *a, const void *b) {
  const double *x = a, *y = b;
  return (x[0] < y[0]) - (x[0] > y[0]);
}
static int print_line_terms(const ih_contour_set *C, const ih_score *s,
                            const ih_score_options *so, int json) {
  size_t n = C->count;
  double *w = malloc((n ? n : 1) * 2 * sizeof *w); /* (F, index) pairs */
  if (!w) return -1;
  for (size_t i = 0; i < n; i++) w[2 * i] = ih_score_line_energy(&C->lines[i], so), w[2 * i + 1] = (double)i;
  qsort(w, n, 2 * sizeof *w, cmp_weight);
  if (json) printf(",\"by_line\":[");
  else printf("line  level  length  vertices  F  share\n");
  for (size_t k = 0; k < n; k++) {
    const ih_polyline *l = &C->lines[(size_t)w[2 * k + 1]];
    double share = s->energy > 0 ? w[2 * k] / s->energy : 0;
    if (json)
      printf("%s{\"level\":%.17g,\"length\":%.17g,\"vertices\":%zu,\"closed\":%s,\"dot\":%s,"
             "\"F\":%.17g,\"share\":%.17g}",
             k ? "," : "", l->level, ih_polyline_length(l), l->n, l->closed ? "true" : "false",
             ih_score_is_dot(l, so) ? "true" : "false", w[2 * k], share);
    else
      printf("%zu  %g  %.6g  %zu  %.6g  %.4f\n", k + 1, l->level, ih_polyline_length(l), l->n,
             w[2 * k], share);
  }
  if (json) printf("]");
  free(w);
  return 0;
}

int cmd_score(int argc, char **argv) {
  static const struct option opts[] = {{"interval", required_argument, 0, 'i'},
                                       {"base", required_argument, 0, 'b'},
                                       {"lambda", required_argument, 0, 'l'},
                                       {"min-slope", required_argument, 0, 'm'},
                                       {"simplify", required_argument, 0, 's'},
                                       {"knoll-max", required_argument, 0, 'K'},
                                       {"saddle", required_argument, 0, 'S'},
                                       {"exact", no_argument, 0, 'x'},
                                       {"json", no_argument, 0, 'j'},
                                       {"lines", no_argument, 0, 'L'},
                                       {"error-png", required_argument, 0, 'p'},
                                       {"clip", required_argument, 0, 'c'},
                                       {"band", required_argument, 0, 'n'},
                                       {"memory", required_argument, 0, 'M'},
                                       {"help", no_argument, 0, 'h'},
                                       {0, 0, 0, 0}};
  ih_score_options so;
  ih_score_options_default(&so);
  int json = 0, per_line = 0, c;
  const char *png = NULL;
  double clip = 0;
  long band = 1;
  double memory = 0;
  optind = 1;
  while ((c = getopt_long(argc, argv, "h", opts, NULL)) != -1) {
    switch (c) {
      case 'i':
        if (cli_parse_double(optarg, &so.interval) || !(so.interval > 0) || !isfinite(so.interval))
          return cli_usage_error("score", "--interval wants a positive number");
        break;
      case 'b':
        if (cli_parse_double(optarg, &so.base) || !isfinite(so.base))
          return cli_usage_error("score", "--base wants a number");
        break;
      case 'l':
        if (cli_parse_double(optarg, &so.lambda) || !(so.lambda >= 0) || !isfinite(so.lambda))
          return cli_usage_error("score", "--lambda wants a number >= 0");
        break;
      case 'm':
        if (cli_parse_double(optarg, &so.min_slope) || !(so.min_slope >= 0) ||
            !isfinite(so.min_slope))
          return cli_usage_error("score", "--min-slope wants a number >= 0");
        break;
      case 'K':
        if (cli_parse_double(optarg, &so.knoll_area) || !(so.knoll_area >= 0) ||
            !isfinite(so.knoll_area))
          return cli_usage_error("score", "--knoll-max wants an area >= 0");
        break;
      case 's':
        if (cli_parse_double(optarg, &so.simplify) || !(so.simplify >= 0) || !isfinite(so.simplify))
          return cli_usage_error("score", "--simplify wants a tolerance >= 0");
        break;
      case 'S':
        if (!strcmp(optarg, "mean")) so.saddle = IH_SADDLE_MEAN;
        else if (!strcmp(optarg, "fixed")) so.saddle = IH_SADDLE_FIXED;
        else return cli_usage_error("score", "--saddle wants mean or fixed");
        break;
      case 'x': so.exact = 1; break;
      case 'j': json = 1; break;
      case 'L': per_line = 1; break;
      case 'p': png = optarg; break;
      case 'c':
        if (cli_parse_double(optarg, &clip) || !(clip > 0) || !isfinite(clip))
          return cli_usage_error("score", "--clip wants a positive number");
        break;
      case 'n':
        if (cli_parse_int(optarg, &band) || band < 1 || band > 65535)
          return cli_usage_error("score", "--band wants a band number from 1");
        break;
      case 'M':
        if (cli_parse_double(optarg, &memory) || !(memory >= 0) || memory > 16777216)
          return cli_usage_error("score", "--memory wants MiB, 0..16777216");
        break;
      case 'h': help(); return IH_EXIT_OK;
      default: return cli_usage_error("score", "unknown option");
    }
  }
  int nargs = argc - optind;
  if (nargs < 1 || nargs > 2) return cli_usage_error("score", "wants a DEM and optionally a contour file");
  const char *dem_path = argv[optind], *cpath = nargs == 2 ? argv[optind + 1] : NULL;
  const char *ins[2] = {dem_path, cpath}, *outs[1] = {png};
  int orc = cli_outputs_check("score", ins, 2, outs, 1);
  if (orc) return orc;
  ih_error err = {0};
  ih_raster T;
  if (ih_raster_read(dem_path, (int)band, &T, &err)) {
    cli_print_error(&err);
    return IH_EXIT_FAILED;
  }
  /* bounded work: the DEM's own isolines are levels x cells */
  if (cli_check_cost(&T, so.base, cpath ? 0 : so.interval, memory, "score")) {
    ih_raster_free(&T);
    return IH_EXIT_USAGE;
  }
  int rc = IH_EXIT_OK;
  ih_contour_set C = {0};
  ih_contour_read_stats rs = {0};
  float *I = png ? malloc(T.nx * T.ny * sizeof *I) : NULL;
  ih_score s;
  if (png && !I) {
    ih_fail(&err, IH_ERR_NOMEM, "out of memory");
    goto fail;
  }
  if (cpath) {
    if (ih_contours_read(cpath, &T, so.interval, so.base, &C, &rs, &err)) goto fail;
    if (so.simplify > 0 && ih_contours_simplify(&C, so.simplify, NULL, &err)) {
      ih_error_prefix(&err, "%s: ", cpath);
      goto fail;
    }
    if (ih_score_contours(&T, &C, &so, &s, I, &err)) {
      ih_error_prefix(&err, "%s: ", dem_path);
      goto fail;
    }
  } else if (ih_score_dem_contours(&T, NULL, &so, &C, &err) ||
             ih_score_contours(&T, &C, &so, &s, I, &err)) { /* = ih_score_dem */
    ih_error_prefix(&err, "%s: ", dem_path);
    goto fail;
  }
  if (!(isfinite(s.mse) && isfinite(s.energy) && isfinite(s.S))) { /* never printed */
    ih_fail(&err, IH_ERR_ARG, "%s: the score is not finite (mse %g, energy %g, S %g)", dem_path,
            s.mse, s.energy, s.S);
    goto fail;
  }
  if (png && ih_score_error_png(png, &T, I, clip, &err)) goto fail;
  ih_honesty hn; /* on the set scored: the normal form */
  if (ih_score_honesty(&T, &C, so.interval, &hn, &err)) {
    ih_error_prefix(&err, "%s: ", dem_path);
    goto fail;
  }
  double ms = ih_score_min_slope(&so);
  if (json) {
    printf("{\"dem\":");
    cli_json_string(stdout, dem_path);
    printf(",\"contours\":");
    if (cpath) cli_json_string(stdout, cpath);
    else printf("null");
    printf(",\"interval\":%.17g,\"base\":%.17g,\"lambda\":%.17g,\"min_slope\":%.17g,"
           "\"simplify\":%.17g,\"knoll_max\":%.17g,\"exact\":%s,\"mse\":%.17g,\"energy\":%.17g,"
           "\"lambda_energy\":%.17g,\"S\":%.17g,\"cells\":%zu,\"lines\":%zu,\"sites\":%zu",
           so.interval, so.base, so.lambda, ms, so.simplify, so.knoll_area, so.exact ? "true" : "false", s.mse,
           s.energy, s.lambda * s.energy, s.S, s.cells, s.lines, s.sites);
    printf(",\"honesty\":{\"vertices\":%zu,\"unchecked\":%zu,\"off_quarter\":%.17g,"
           "\"off_half\":%.17g,\"median\":%.17g,\"max\":%.17g}",
           hn.vertices, hn.unchecked, hn.share_quarter, hn.share_half, hn.median, hn.max);
    if (per_line && print_line_terms(&C, &s, &so, 1)) goto nomem;
    if (cpath)
      printf(",\"read\":{\"features\":%zu,\"level_field\":%zu,\"level_z\":%zu,\"level_dem\":%zu,"
             "\"reversed\":%zu,\"declared\":%zu,\"skipped\":%zu}",
             rs.features, rs.level_field, rs.level_z, rs.level_dem, rs.reversed, rs.declared,
             rs.skipped);
    printf("}\n");
  } else {
    printf("%s: %zu cells, %zu contour lines%s%s, %zu interpolation sites\n", dem_path, s.cells,
           s.lines, cpath ? " from " : " (own isolines)", cpath ? cpath : "", s.sites);
    if (cpath)
      printf("  read: %zu lines (levels: %zu from a field, %zu from Z, %zu from the DEM), "
             "%zu reversed, %zu with a declared direction, %zu skipped\n",
             rs.features, rs.level_field, rs.level_z, rs.level_dem, rs.reversed, rs.declared,
             rs.skipped);
    printf("  interval %g, lambda %g, min slope %g, simplify %g, dots up to %g%s\n", so.interval,
           so.lambda, ms, so.simplify, so.knoll_area, so.exact ? ", exact" : "");
    /* the two terms of S side by side: mse and lambda * energy */
    printf("mse     %.9g\nenergy  %.9g\nlambda*energy %.9g\nS       %.9g\n", s.mse, s.energy,
           s.lambda * s.energy, s.S);
    printf("honesty |T - level| at %zu vertices: %.4g %% > interval/4 (%g), %.4g %% > "
           "interval/2 (%g), median %.6g, largest %.6g%s\n",
           hn.vertices, 100 * hn.share_quarter, so.interval / 4, 100 * hn.share_half,
           so.interval / 2, hn.median, hn.max, hn.unchecked ? " (some vertices without data)" : "");
    if (png) printf("wrote %s\n", png);
    if (per_line && print_line_terms(&C, &s, &so, 0)) goto nomem;
  }
  goto done;
nomem:
  ih_fail(&err, IH_ERR_NOMEM, "out of memory listing %zu lines", C.count);
fail:
  cli_print_error(&err);
  rc = IH_EXIT_FAILED;
done:
  free(I);
  ih_contour_set_free(&C);
  ih_raster_free(&T);
  return rc;
}
