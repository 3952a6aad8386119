# famc_generate_syntax(<target> TABLE <xml> NAME <basename> [DIR <subdir>])
# Runs famc-gen on TABLE at build time and adds the generated source to <target>.
# The header is included as "<DIR>/<NAME>.h" from the binary directory.
function(famc_generate_syntax target)
  cmake_parse_arguments(G "" "TABLE;NAME;DIR" "" ${ARGN})
  if(NOT G_DIR)
    set(G_DIR codec/syntax)
  endif()
  set(out_dir ${CMAKE_BINARY_DIR}/generated/${G_DIR})
  set(header ${out_dir}/${G_NAME}.h)
  set(source ${out_dir}/${G_NAME}.cc)
  file(MAKE_DIRECTORY ${out_dir})
  add_custom_command(
    OUTPUT ${header} ${source}
    COMMAND famc-gen ${G_TABLE} ${header} ${source} --header-include ${G_DIR}/${G_NAME}.h
    DEPENDS famc-gen ${G_TABLE}
    COMMENT "Generating ${G_DIR}/${G_NAME} from ${G_TABLE}"
    VERBATIM)
  target_sources(${target} PRIVATE ${header} ${source})
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated>)
endfunction()
