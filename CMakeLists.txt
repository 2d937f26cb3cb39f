# isohyp: lidar to orienteering-map contours.
# One library (libisohyp, sources under src/<stage>/), the `isohyp` program (src/cli/),
# unit and integration tests (tests/), fuzz targets (fuzz/, clang only) and benchmarks (bench/).
cmake_minimum_required(VERSION 3.20)
project(isohyp VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()
set(CMAKE_C_FLAGS_RELWITHDEBINFO "-O2 -g")

option(IH_WERROR "Treat compiler warnings as errors (scripts/build.sh, scripts/test.sh and CI turn it on)" OFF)
option(IH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(IH_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(IH_BENCH "Build benchmark programs" ON)

add_compile_options(-Wall -Wextra -D_POSIX_C_SOURCE=200809L -D_FILE_OFFSET_BITS=64)
if(IH_WERROR)
  add_compile_options(-Werror)
endif()
if(IH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

if(IH_FUZZ)
  # coverage instrumentation for the library the fuzz targets link
  add_compile_options($<$<COMPILE_LANGUAGE:C>:-fsanitize=fuzzer-no-link,address,undefined>
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PROJ REQUIRED IMPORTED_TARGET proj)
pkg_check_modules(GDAL REQUIRED IMPORTED_TARGET gdal)
pkg_check_modules(LIBXML2 REQUIRED IMPORTED_TARGET libxml-2.0)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)

# The shared data folder (../shared beside the checkout): read in place by the tests and
# the default source of the WMM coefficients that `cmake --install` installs.
get_filename_component(IH_SHARED_DEFAULT "${CMAKE_SOURCE_DIR}/../shared" ABSOLUTE)
set(IH_SHARED "${IH_SHARED_DEFAULT}" CACHE PATH "The shared data folder (../shared)")

# The one version: project(VERSION) above, as IH_VERSION in the generated ih_version.h.
set(IH_GENERATED_DIR ${CMAKE_BINARY_DIR}/generated)
configure_file(${CMAKE_SOURCE_DIR}/cmake/ih_version.h.in ${IH_GENERATED_DIR}/ih_version.h @ONLY)

# The library: every .c under src/ except the front ends (cli, server).
file(GLOB_RECURSE IH_LIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*.c)
list(FILTER IH_LIB_SOURCES EXCLUDE REGEX "/src/(cli|server)/")
# the server's JSON writer and parser are the library's too (src/cluster reads and writes PLAN.json)
list(APPEND IH_LIB_SOURCES ${CMAKE_SOURCE_DIR}/src/server/json.c)
add_library(isohyp_lib STATIC ${IH_LIB_SOURCES})
set_target_properties(isohyp_lib PROPERTIES OUTPUT_NAME isohyp)
target_include_directories(isohyp_lib PUBLIC ${CMAKE_SOURCE_DIR}/include PRIVATE ${CMAKE_SOURCE_DIR}/src
                           ${IH_GENERATED_DIR})
target_link_libraries(isohyp_lib PUBLIC Threads::Threads PkgConfig::PROJ PkgConfig::GDAL PkgConfig::LIBXML2 PkgConfig::CAIRO m)

# `isohyp serve`: the HTTP server (src/server/, libmicrohttpd) and the web app's files,
# embedded by cmake/web.cmake; a library of its own so that its unit tests and the JSON
# fuzz target link it.
file(GLOB IH_SERVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/server/*.c)
list(FILTER IH_SERVER_SOURCES EXCLUDE REGEX "/src/server/json\\.c$")
pkg_check_modules(MHD REQUIRED IMPORTED_TARGET libmicrohttpd)
add_library(isohyp_server STATIC ${IH_SERVER_SOURCES})
target_include_directories(isohyp_server PUBLIC ${CMAKE_SOURCE_DIR}/src PRIVATE ${IH_GENERATED_DIR})
target_link_libraries(isohyp_server PUBLIC isohyp_lib PkgConfig::MHD)
include(cmake/web.cmake)

file(GLOB IH_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/cli/*.c)
add_executable(isohyp ${IH_CLI_SOURCES})
target_include_directories(isohyp PRIVATE ${CMAKE_SOURCE_DIR}/src ${IH_GENERATED_DIR})
target_link_libraries(isohyp PRIVATE isohyp_server isohyp_lib)
# Lets src/cli/cli_wmm.c find the shared WMM coefficients (../shared/data/wmm) from a build
# in the source tree; an installed isohyp finds its own copy first (<bin>/../share/isohyp).
target_compile_definitions(isohyp PRIVATE IH_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# `cmake --install B [--prefix P]`: P/bin/isohyp and P/share/isohyp/WMM2025.COF, the WMM
# coefficients read from the shared data at configure time (never copied into the
# repository; name another copy with -DIH_WMM_COF=FILE). Without them the install says so
# and installs the binary alone (isohyp magnetic then wants --wmm or $ISOHYP_WMM).
install(TARGETS isohyp RUNTIME DESTINATION bin)
set(IH_WMM_COF "${IH_SHARED}/data/wmm/WMM2025.COF" CACHE FILEPATH
    "The WMM2025 coefficient file that cmake --install puts in share/isohyp/")
if(EXISTS "${IH_WMM_COF}")
  install(FILES "${IH_WMM_COF}" DESTINATION share/isohyp RENAME WMM2025.COF)
else()
  message(STATUS "WMM coefficients not found (${IH_WMM_COF}): cmake --install will skip "
                 "share/isohyp/WMM2025.COF (set -DIH_WMM_COF=FILE)")
  install(CODE "message(STATUS \"Skipping share/isohyp/WMM2025.COF: ${IH_WMM_COF} not found at configure time (-DIH_WMM_COF=FILE)\")")
endif()

enable_testing()
add_subdirectory(tests)
if(IH_FUZZ)
  add_subdirectory(fuzz)
endif()
if(IH_BENCH)
  add_subdirectory(bench)
endif()
