find_package(GTest REQUIRED)
include(GoogleTest)

# famc_test(<name> SOURCES ... [LIBS ...]): one GoogleTest binary, its tests registered with ctest.
function(famc_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE famc_codec GTest::gtest_main ${T_LIBS})
  target_compile_definitions(${name} PRIVATE
    FAMC_SHARED_DIR="${FAMC_SHARED_DIR}"
    FAMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FAMC_BINARY_DIR="${CMAKE_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

famc_test(stream_syntax_test SOURCES stream_syntax_test.cc test_util.cc)
famc_test(entropy_blocks_test SOURCES entropy_blocks_test.cc test_util.cc symbols_util.cc)
famc_test(cabac_engine_test SOURCES cabac_engine_test.cc)
famc_test(entropy_roundtrip_test SOURCES entropy_roundtrip_test.cc)
famc_test(ld_reconstruction_test SOURCES ld_reconstruction_test.cc)
famc_test(ld_nonlinear_batch_test SOURCES ld_nonlinear_batch_test.cc)
# Its scalar oracle (local_frame.h, inlined here) must round as the decoder's: no fused ops.
target_compile_options(ld_nonlinear_batch_test PRIVATE -ffp-contract=off)
famc_test(conformance_syntax_test SOURCES conformance_syntax_test.cc test_util.cc symbols_util.cc)
famc_test(mesh_io_test SOURCES mesh_io_test.cc test_util.cc)
famc_test(ld_decomposition_test SOURCES ld_decomposition_test.cc test_util.cc symbols_util.cc)
famc_test(decoder_test SOURCES decoder_test.cc test_util.cc symbols_util.cc)
famc_test(animation_io_test SOURCES animation_io_test.cc test_util.cc)
famc_test(ld_encoder_test SOURCES ld_encoder_test.cc test_util.cc)
famc_test(encoder_test SOURCES encoder_test.cc test_util.cc)
famc_test(bounded_quantisation_test SOURCES bounded_quantisation_test.cc)
famc_test(motion_model_test SOURCES motion_model_test.cc test_util.cc)
famc_test(ld_motion_fit_test SOURCES ld_motion_fit_test.cc)
famc_test(metrics_test SOURCES metrics_test.cc test_util.cc)
famc_test(baselines_test SOURCES baselines_test.cc)
famc_test(temporary_file_test SOURCES temporary_file_test.cc test_util.cc)
target_compile_definitions(metrics_test PRIVATE FAMC_CLI="$<TARGET_FILE:famc>")
add_dependencies(metrics_test famc)

famc_test(decoder_scalability_test SOURCES decoder_scalability_test.cc test_util.cc)
famc_test(validate_test SOURCES validate_test.cc test_util.cc)
famc_test(validation_rules_test SOURCES validation_rules_test.cc test_util.cc)
famc_test(robustness_test SOURCES robustness_test.cc test_util.cc)
famc_test(cli_test SOURCES cli_test.cc test_util.cc)
target_compile_definitions(cli_test PRIVATE FAMC_CLI="$<TARGET_FILE:famc>")
add_dependencies(cli_test famc)

# The conformance harness; and the reference suite through `famc conform`, with the JUnit
# report CI collects (build/conformance-junit.xml), when ../shared/conformance is there.
famc_test(conformance_harness_test SOURCES conformance_harness_test.cc test_util.cc
          LIBS famc_conformance pugixml::pugixml)
target_compile_definitions(conformance_harness_test PRIVATE FAMC_CLI="$<TARGET_FILE:famc>")
add_dependencies(conformance_harness_test famc)
if(EXISTS ${FAMC_SHARED_DIR}/conformance)
  add_test(NAME conformance_reference_suite
           COMMAND famc conform ${PROJECT_SOURCE_DIR}/conformance/suites/reference-software.xml
                   --report junit ${CMAKE_BINARY_DIR}/conformance-junit.xml -q)
  set_tests_properties(conformance_reference_suite PROPERTIES
                       ENVIRONMENT "FAMC_SHARED=${FAMC_SHARED_DIR}")
endif()
# The project's own regression streams (streams/syntax), always.
add_test(NAME conformance_famc_streams_suite
         COMMAND famc conform ${PROJECT_SOURCE_DIR}/conformance/suites/famc-streams.xml
                 --report junit ${CMAKE_BINARY_DIR}/famc-streams-junit.xml -q)
# The encoder's regression suite (streams/encoded): its streams decoded, and made again.
add_test(NAME conformance_famc_encoded_suite
         COMMAND famc conform ${PROJECT_SOURCE_DIR}/conformance/suites/famc-encoded.xml
                 --report junit ${CMAKE_BINARY_DIR}/famc-encoded-junit.xml -q)
famc_test(synthetic_animation_test SOURCES synthetic_animation_test.cc)

# Unit tests of descriptors, visitors and the generator.
include(${CMAKE_CURRENT_SOURCE_DIR}/syntax_tests.cmake)

# Benchmarks (Google Benchmark), built when the library is there; never run by ctest.
find_package(benchmark QUIET)
option(FAMC_BUILD_BENCH "Build the benchmarks in tests/bench" ${benchmark_FOUND})
if(FAMC_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# Ecosystem (issue #8): glTF output, famc convert, famc rd, the installed package.
famc_test(gltf_test SOURCES gltf_test.cc test_util.cc)
famc_test(convert_test SOURCES convert_test.cc test_util.cc LIBS pugixml::pugixml)
target_compile_definitions(convert_test PRIVATE FAMC_CLI="$<TARGET_FILE:famc>")
add_dependencies(convert_test famc)
# The installed package: cmake --install to a temporary prefix, then tools/examples built
# against it with find_package(famc).
add_test(NAME install_package
         COMMAND ${CMAKE_COMMAND} -DBINARY_DIR=${CMAKE_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_package
                 -DLIBDIR=${CMAKE_INSTALL_LIBDIR}
                 -DGENERATOR=${CMAKE_GENERATOR} -DCXX=${CMAKE_CXX_COMPILER}
                 -DBUILD_TYPE=${CMAKE_BUILD_TYPE} "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}"
                 "-DLINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
set_tests_properties(install_package PROPERTIES TIMEOUT 300)

# Coverage (issue #14): the points, their measurement, and the coverage suite (streams/coverage).
famc_test(coverage_test SOURCES coverage_test.cc test_util.cc LIBS famc_conformance)
add_test(NAME conformance_famc_coverage_suite
         COMMAND famc conform ${PROJECT_SOURCE_DIR}/conformance/suites/famc-coverage.xml
                 --report junit ${CMAKE_BINARY_DIR}/famc-coverage-junit.xml -q
                 --coverage ${CMAKE_BINARY_DIR}/famc-coverage.md)
add_test(NAME coverage_famc_coverage_suite_complete
         COMMAND famc coverage ${PROJECT_SOURCE_DIR}/conformance/suites/famc-coverage.xml --complete)
add_test(NAME coverage_validate_rules_complete
         COMMAND famc coverage --rules ${PROJECT_SOURCE_DIR}/conformance/suites/famc-streams.xml
                 --complete)

# famc inspect (issue 16): the library side and the command; then the page in headless
# Chromium (tests/inspect/browser_test.py: skipped, exit 77, without chromium or libjs-three),
# which writes a screenshot of each panel to build/inspect-screenshots/.
find_package(ZLIB REQUIRED)
famc_test(inspect_test SOURCES inspect_test.cc test_util.cc command_util.cc
          LIBS famc_inspect ZLIB::ZLIB)
target_compile_definitions(inspect_test PRIVATE FAMC_CLI="$<TARGET_FILE:famc>")
add_dependencies(inspect_test famc)
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME inspect_browser
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/inspect/browser_test.py
                   --famc $<TARGET_FILE:famc> --source ${PROJECT_SOURCE_DIR}
                   --out ${CMAKE_BINARY_DIR}/inspect-screenshots)
  set_tests_properties(inspect_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
endif()
