add_executable(famc famc/main.cc famc/syntax_commands.cc famc/validate_command.cc famc/limit_options.cc famc/demo.cc famc/decode_command.cc famc/encode_command.cc)
target_link_libraries(famc PRIVATE famc_codec)
target_sources(famc PRIVATE famc/conform_command.cc)
target_sources(famc PRIVATE famc/metrics_command.cc famc/bench_command.cc famc/bench_util.cc
                            famc/bench_speed.cc famc/bench_decode.cc)
target_sources(famc PRIVATE famc/synth_command.cc)
target_sources(famc PRIVATE famc/convert_command.cc famc/rd_command.cc)
target_link_libraries(famc PRIVATE famc_conformance)
set_target_properties(famc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
