# libFuzzer targets (FAMC_BUILD_FUZZERS=ON, clang only): see tests/fuzz/README.md.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "FAMC_BUILD_FUZZERS needs clang (CXX=clang++), not ${CMAKE_CXX_COMPILER_ID}")
endif()

# The library is instrumented for coverage and the sanitizers; only the targets get
# libFuzzer's main().
set(_famc_fuzz_flags -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                     -fno-sanitize-recover=undefined)
target_compile_options(famc_codec PRIVATE ${_famc_fuzz_flags})
target_link_options(famc_codec INTERFACE -fsanitize=address,undefined)

function(famc_fuzzer name)
  add_executable(${name} ${name}.cc fuzz_util.cc)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined
                                         -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${name} PRIVATE famc_codec)
  target_compile_definitions(${name} PRIVATE FAMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             FAMC_SHARED_DIR="${FAMC_SHARED_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endfunction()

famc_fuzzer(fuzz_syntax)
famc_fuzzer(fuzz_cabac_blocks)
famc_fuzzer(fuzz_decode_demo)
famc_fuzzer(fuzz_decode_dance)
famc_fuzzer(fuzz_mesh_readers)
famc_fuzzer(fuzz_animation_readers)
