# fuzz/: libFuzzer targets (clang). Each fuzz_*.c is one target, built with ASan and
# UBSan, with a ctest test labelled "fuzz" replaying its committed corpus
# fuzz/corpus/<target>/ (seeds from make_seeds.py and the reproducers of fixed bugs);
# the whole-file targets (fuzz_las_file, fuzz_copc) also replay every shared lidar file
# (../shared/data/lidar, read in place).
# To fuzz for real, one target at a time:
#   build-fuzz/fuzz/fuzz_las_file -max_total_time=600 -rss_limit_mb=2048 -timeout=10 \
#     WORKDIR fuzz/corpus/fuzz_las_file
if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "IH_FUZZ needs clang: CC=clang cmake -DIH_FUZZ=ON ...")
endif()
file(GLOB IH_FUZZ_TARGETS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.c)
add_custom_target(fuzz_all)
foreach(src ${IH_FUZZ_TARGETS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  add_dependencies(fuzz_all ${name})
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/src)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${name} PRIVATE isohyp_lib)
  add_test(NAME ${name}_corpus
           COMMAND ${name} -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set_tests_properties(${name}_corpus PROPERTIES LABELS fuzz)
endforeach()
foreach(name fuzz_las_file fuzz_copc)
  add_test(NAME ${name}_shared
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/replay_shared.sh $<TARGET_FILE:${name}> ${IH_SHARED})
  set_tests_properties(${name}_shared PROPERTIES LABELS fuzz SKIP_RETURN_CODE 77)
endforeach()
# The .omap/.xmap reader also replays the shared Mapper files (../shared/data/omap).
add_test(NAME fuzz_omap_shared
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/replay_shared.sh $<TARGET_FILE:fuzz_omap> ${IH_SHARED} omap)
set_tests_properties(fuzz_omap_shared PROPERTIES LABELS fuzz SKIP_RETURN_CODE 77)
# The JSON parser is part of the server front end (src/server/, not in libisohyp):
# its fuzz target links the server library.
if(TARGET fuzz_json)
  target_link_libraries(fuzz_json PRIVATE isohyp_server)
endif()
