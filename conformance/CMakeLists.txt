# The conformance harness: suite manifests, the runner, comparisons and reports.
add_library(famc_conformance manifest.cc compare.cc runner.cc report.cc coverage_report.cc coverage_streams.cc)
target_link_libraries(famc_conformance PUBLIC famc_codec PRIVATE pugixml::pugixml)
find_package(Threads REQUIRED)
target_link_libraries(famc_conformance PRIVATE Threads::Threads)
