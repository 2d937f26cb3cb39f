/* src/server/styles.h: GET /api/styles, how the page draws each ISOM 2017-2 symbol of the
 * preview's layers: the table of the map's picture (src/map/isom_style.c, the one source
 * of the ISOM colours and patterns), each part with its ink as RGB. */
#ifndef IH_SERVER_STYLES_H
#define IH_SERVER_STYLES_H

/* {"inks": [{"name", "rgb"}...] bottom first, "styles": [{"code", "parts": [{"kind",
 * "ink", "rgb", "width", "size", "size2", "spacing", "dash", "gap"}]}]}, lengths in mm of
 * paper at 1:15000; malloc'd, NULL when out of memory. */
char *styles_json(void);

#endif
