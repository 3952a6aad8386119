add_executable(famc famc/main.cc famc/syntax_commands.cc famc/validate_command.cc famc/demo.cc famc/decode_command.cc)
target_link_libraries(famc PRIVATE famc_codec)
set_target_properties(famc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
