add_executable(famc famc/main.cc famc/syntax_commands.cc famc/validate_command.cc famc/limit_options.cc famc/demo.cc famc/decode_command.cc famc/encode_command.cc)
target_link_libraries(famc PRIVATE famc_codec)
target_sources(famc PRIVATE famc/conform_command.cc famc/coverage_command.cc)
target_sources(famc PRIVATE famc/metrics_command.cc famc/bench_command.cc famc/bench_util.cc
                            famc/bench_speed.cc famc/bench_decode.cc)
target_sources(famc PRIVATE famc/synth_command.cc famc/huge_pages.cc)
target_sources(famc PRIVATE famc/convert_command.cc famc/rd_command.cc)
target_link_libraries(famc PRIVATE famc_conformance)
set_target_properties(famc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
# The hand-built streams of the coverage suite (conformance/suites/make_famc_coverage_suite.py).
add_executable(famc-coverage-streams coverage/make_coverage_streams.cc)
target_link_libraries(famc-coverage-streams PRIVATE famc_conformance famc_codec)
set_target_properties(famc-coverage-streams PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# famc inspect's page builder: tools/inspect/*.cc, and the page's own files (HTML skeleton,
# CSS, scripts in the order they run) embedded at build time.
include(FamcEmbed)
set(FAMC_INSPECT_PAGE
    inspect/page/inspect.html inspect/page/inspect.css
    inspect/page/util.js inspect/page/summary.js inspect/page/syntax.js inspect/page/hex.js
    inspect/page/ldframes.js inspect/page/validation.js inspect/page/viewer.js
    inspect/page/selftest.js inspect/page/main.js)
list(TRANSFORM FAMC_INSPECT_PAGE PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
famc_embed_files(OUTPUT ${CMAKE_BINARY_DIR}/generated/tools/inspect/page_assets.cc
                 HEADER tools/inspect/page_assets.h NAMESPACE famc::inspect
                 FILES ${FAMC_INSPECT_PAGE})
add_library(famc_inspect STATIC inspect/report.cc inspect/report_stream.cc inspect/report_view.cc
            ${CMAKE_BINARY_DIR}/generated/tools/inspect/page_assets.cc)
find_package(ZLIB REQUIRED)
target_link_libraries(famc_inspect PUBLIC famc_codec PRIVATE ZLIB::ZLIB)
target_sources(famc PRIVATE famc/inspect_command.cc)
target_link_libraries(famc PRIVATE famc_inspect)
