# Tests. Unit tests: every tests/unit/test_*.c is one executable and one ctest test,
# labelled "unit" (the sanitizer build runs these). Integration tests: the shell scripts
# in tests/*/ that run the `isohyp` program on ../shared data, labelled "data".
# IH_SHARED (CMakeLists.txt) is the shared data folder; tests skip (exit 77) when it is
# missing unless CI=true.

file(GLOB IH_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/test_*.c)
foreach(src ${IH_UNIT_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE isohyp_lib)
  target_compile_definitions(${name} PRIVATE IH_SHARED_DIR="${IH_SHARED}")
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS unit SKIP_RETURN_CODE 77
    ENVIRONMENT "IH_SHARED=${IH_SHARED}")
endforeach()

file(GLOB IH_SCRIPT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/test_*.sh)
foreach(src ${IH_SCRIPT_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_test(NAME ${name} COMMAND bash ${src})
  set_tests_properties(${name} PROPERTIES LABELS data SKIP_RETURN_CODE 77
    ENVIRONMENT "IH_SHARED=${IH_SHARED};ISOHYP=$<TARGET_FILE:isohyp>;IH_BUILD=${CMAKE_BINARY_DIR};IH_SOURCE=${CMAKE_SOURCE_DIR}")
endforeach()

# The test-only LAZ encoder (tests/unit/laz_test_encoder.c), compiled once and linked into
# the tests that write LAZ streams or files to decode.
add_library(laz_test_encoder STATIC ${CMAKE_CURRENT_SOURCE_DIR}/unit/laz_test_encoder.c)
target_include_directories(laz_test_encoder PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(laz_test_encoder PUBLIC isohyp_lib)
foreach(name test_laz_arith test_laz_chunks test_laz_roundtrip test_laz_layered test_las_window
             test_memory_bound)
  if(TARGET ${name})
    target_link_libraries(${name} PRIVATE laz_test_encoder)
  endif()
endforeach()

# The contour topology test checks crossings with GEOS, independently of the library
# (which does not use GEOS): link it into that test alone.
if(TARGET test_contour_topology)
  pkg_check_modules(GEOS REQUIRED IMPORTED_TARGET geos)
  target_link_libraries(test_contour_topology PRIVATE PkgConfig::GEOS)
endif()

# ---- CGAL reference for the triangulation tests (test-only C++; libisohyp never uses CGAL).
# tests/cgal/nn_reference prints CGAL's natural-neighbour coordinates; test_tin_cgal
# (a unit test from the glob above) runs it. Without CGAL the test is built without the
# program's path and fails, saying why.
find_package(CGAL QUIET)
if(CGAL_FOUND)
  add_executable(nn_reference ${CMAKE_CURRENT_SOURCE_DIR}/cgal/nn_reference.cpp)
  target_link_libraries(nn_reference PRIVATE CGAL::CGAL)
  target_compile_definitions(nn_reference PRIVATE NDEBUG)
  target_compile_definitions(test_tin_cgal PRIVATE IH_NN_REFERENCE="$<TARGET_FILE:nn_reference>")
  add_dependencies(test_tin_cgal nn_reference)
else()
  message(WARNING "CGAL not found: test_tin_cgal will fail (install libcgal-dev, see scripts/install-deps.sh)")
endif()

# The JSON writer/parser belongs to the server front end (src/server/, not in libisohyp):
# its unit test links the server library.
if(TARGET test_json)
  target_link_libraries(test_json PRIVATE isohyp_server)
endif()

# ---- CGAL reference for the score's re-interpolation (test-only C++; libisohyp never
# uses CGAL). tests/cgal/z1_reference prints CGAL's sibson_c1_interpolation;
# test_score_cgal (a unit test from the glob above) runs it. Without CGAL the test is
# built without the program's path and fails, saying why.
find_package(CGAL QUIET)
if(CGAL_FOUND AND TARGET test_score_cgal)
  add_executable(z1_reference ${CMAKE_CURRENT_SOURCE_DIR}/cgal/z1_reference.cpp)
  target_link_libraries(z1_reference PRIVATE CGAL::CGAL)
  target_compile_definitions(z1_reference PRIVATE NDEBUG)
  # CGAL's sibson_c1_interpolation declares its value/gradient pairs uninitialised
  target_compile_options(z1_reference PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
  target_compile_definitions(test_score_cgal PRIVATE IH_Z1_REFERENCE="$<TARGET_FILE:z1_reference>")
  add_dependencies(test_score_cgal z1_reference)
elseif(NOT CGAL_FOUND)
  message(WARNING "CGAL not found: test_score_cgal will fail (install libcgal-dev, see scripts/install-deps.sh)")
endif()

# tests/lidar/test_truncated_cli.sh preloads this library to truncate its input at a
# fixed point of the read (see tests/lidar/truncate_shim.c).
add_library(ih_truncate_shim MODULE ${CMAKE_CURRENT_SOURCE_DIR}/lidar/truncate_shim.c)
target_link_libraries(ih_truncate_shim PRIVATE ${CMAKE_DL_LIBS})

# tests/cli/test_atomic_outputs.sh preloads this library to make the disk look full for
# one output (see tests/cli/enospc_shim.c).
add_library(ih_enospc_shim MODULE ${CMAKE_CURRENT_SOURCE_DIR}/cli/enospc_shim.c)
target_link_libraries(ih_enospc_shim PRIVATE ${CMAKE_DL_LIBS})

# ---- An independent S_λ (test-only C++ on CGAL, GEOS and GDAL; libisohyp uses neither
# CGAL nor GEOS). tests/cgal/score_reference scores a contour file against a DEM from the
# convention documented in isohyp/score.h; tests/score/test_score_reference.sh compares it
# with `isohyp score`. Without CGAL or GEOS the program is not built and the test fails,
# saying why (IH_SCORE_REFERENCE unset).
find_package(CGAL QUIET)
pkg_check_modules(GEOS_REF IMPORTED_TARGET geos)
if(CGAL_FOUND AND GEOS_REF_FOUND AND TEST test_score_reference)
  add_executable(score_reference ${CMAKE_CURRENT_SOURCE_DIR}/cgal/score_reference.cpp)
  target_link_libraries(score_reference PRIVATE CGAL::CGAL PkgConfig::GEOS_REF PkgConfig::GDAL)
  # optimised in every configuration (it is a reference tool, not the code under test)
  target_compile_definitions(score_reference PRIVATE NDEBUG)
  target_compile_options(score_reference PRIVATE -O2
    $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
  set_property(TEST test_score_reference test_score_declared APPEND PROPERTY ENVIRONMENT
    "IH_SCORE_REFERENCE=$<TARGET_FILE:score_reference>")
elseif(TEST test_score_reference)
  message(WARNING "CGAL or GEOS not found: test_score_reference will fail (install libcgal-dev and libgeos-dev, see scripts/install-deps.sh)")
endif()
