/* src/cli/cli_wmm.c: finding the WMM coefficient file (see cli_wmm.h).
 *
 * Why these places: the coefficients are public-domain figures, but the project never
 * copies shared data into the repository, so the library cannot embed them and reads the
 * file at run time. A user names it with --wmm or ISOHYP_WMM. Without either, an installed
 * isohyp finds the copy installed beside it (../share/isohyp, located through
 * /proc/self/exe, not the current directory), and a build from the source tree finds the
 * shared data folder next to the checkout (the same ../shared the tests use), whose path
 * CMake compiles in as IH_SOURCE_DIR. Both defaults are only tried when they exist. */
#include "cli/cli_wmm.h"

#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "base/ih_base.h"
#include "cli/cli.h"

static int is_file(const char *path) {
  struct stat sb;
  return stat(path, &sb) == 0 && S_ISREG(sb.st_mode);
}

static int load_one(const char *path, const char *why, ih_wmm_model **out) {
  ih_error err = {0};
  if (ih_wmm_load(path, out, &err) == IH_OK) return 0;
  ih_error_prefix(&err, "%s: ", why);
  cli_print_error(&err);
  return 1;
}

int cli_wmm_load(const char *option, ih_wmm_model **out) {
  *out = NULL;
  if (option) return load_one(option, "--wmm", out);
  const char *env = getenv("ISOHYP_WMM");
  if (env && *env) return load_one(env, "ISOHYP_WMM", out);

  char installed[IH_PATH_MAX + 64] = "";
  char exe[IH_PATH_MAX];
  ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n > 0) {
    exe[n] = '\0';
    char *slash = strrchr(exe, '/');
    if (slash) {
      *slash = '\0';
      snprintf(installed, sizeof installed, "%s/../share/isohyp/%s", exe, CLI_WMM_FILE);
    }
  }
  if (installed[0] && is_file(installed)) return load_one(installed, "installed model", out);
  const char *source = "";
#ifdef IH_SOURCE_DIR
  source = IH_SOURCE_DIR "/../shared/data/wmm/" CLI_WMM_FILE;
  if (is_file(source)) return load_one(source, "shared data", out);
#endif
  ih_error err = {0};
  ih_fail(&err, IH_ERR_IO,
          "no World Magnetic Model coefficient file found (looked for %s%s%s%s); "
          "name one with --wmm FILE or the environment variable ISOHYP_WMM "
          "(NOAA's %s, https://www.ncei.noaa.gov/products/world-magnetic-model)",
          installed[0] ? installed : "<binary dir>/../share/isohyp/" CLI_WMM_FILE,
          source[0] ? " and " : "", source, source[0] ? "" : " (no source tree path compiled in)",
          CLI_WMM_FILE);
  cli_print_error(&err);
  return 1;
}
