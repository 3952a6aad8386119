# Google Benchmark programs: built with the tests, run by hand (never by ctest).
add_executable(entropy_bench entropy_bench.cc bench_report.cc)
target_link_libraries(entropy_bench PRIVATE famc_codec benchmark::benchmark)
target_compile_definitions(entropy_bench PRIVATE FAMC_SHARED_DIR="${FAMC_SHARED_DIR}")
add_executable(decoder_bench decoder_bench.cc ../test_util.cc)
target_link_libraries(decoder_bench PRIVATE famc_codec benchmark::benchmark)
target_compile_definitions(decoder_bench PRIVATE FAMC_SHARED_DIR="${FAMC_SHARED_DIR}")
