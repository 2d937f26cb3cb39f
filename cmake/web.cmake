# cmake/web.cmake: the web app of `isohyp serve`, built into the server library (isohyp_server), so into the isohyp binary.
# Leaflet comes from npm at the version web/package-lock.json records: when
# web/node_modules is missing, configuring runs `npm ci --prefix web` (needs node + npm
# and the npm registry once; nothing of node is needed at run time). The files are then
# turned into a C array (cmake/embed_web.cmake) at build time, again whenever one changes.
set(IH_WEB_DIR ${CMAKE_SOURCE_DIR}/web)
set(IH_LEAFLET_DIR ${IH_WEB_DIR}/node_modules/leaflet)
if(NOT EXISTS ${IH_LEAFLET_DIR}/dist/leaflet.js)
  find_program(IH_NPM npm)
  if(NOT IH_NPM)
    message(FATAL_ERROR "isohyp serve embeds Leaflet from npm: install npm (scripts/install-deps.sh) "
                        "or run 'npm ci --prefix web'")
  endif()
  message(STATUS "web: npm ci --prefix web (Leaflet)")
  execute_process(COMMAND ${IH_NPM} ci --prefix ${IH_WEB_DIR} --no-audit --no-fund
                  RESULT_VARIABLE npm_rc OUTPUT_QUIET)
  if(NOT npm_rc EQUAL 0 OR NOT EXISTS ${IH_LEAFLET_DIR}/dist/leaflet.js)
    message(FATAL_ERROR "web: 'npm ci --prefix web' failed (${npm_rc})")
  endif()
endif()
file(GLOB IH_WEB_FILES CONFIGURE_DEPENDS ${IH_WEB_DIR}/*.html ${IH_WEB_DIR}/*.js
     ${IH_WEB_DIR}/*.css ${IH_WEB_DIR}/*.svg ${IH_LEAFLET_DIR}/dist/images/*.png)
set(IH_WEB_C ${CMAKE_BINARY_DIR}/web_assets.c)
add_custom_command(
  OUTPUT ${IH_WEB_C}
  COMMAND ${CMAKE_COMMAND} -DOUT=${IH_WEB_C} -DWEB_DIR=${IH_WEB_DIR} -DLEAFLET_DIR=${IH_LEAFLET_DIR}
          -P ${CMAKE_SOURCE_DIR}/cmake/embed_web.cmake
  DEPENDS ${IH_WEB_FILES} ${IH_LEAFLET_DIR}/dist/leaflet.js ${IH_LEAFLET_DIR}/dist/leaflet.css
          ${IH_LEAFLET_DIR}/package.json ${CMAKE_SOURCE_DIR}/cmake/embed_web.cmake
  COMMENT "Embedding the web app (web/, Leaflet)"
  VERBATIM)
target_sources(isohyp_server PRIVATE ${IH_WEB_C})
