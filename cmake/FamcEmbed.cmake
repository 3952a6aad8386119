# famc_embed_files(OUTPUT <file.cc> HEADER <header> NAMESPACE <ns> FILES <file>...): a generated
# C++ source defining `const PageAsset kPageAssets[]` (name, contents) and kPageAssetCount from
# the files, rebuilt when one changes, so that text assets (a page's HTML, CSS, JavaScript)
# live in files of their own and not as strings in C++.
set(FAMC_EMBED_SCRIPT ${CMAKE_CURRENT_LIST_DIR}/embed_files.cmake)

function(famc_embed_files)
  cmake_parse_arguments(E "" "OUTPUT;HEADER;NAMESPACE" "FILES" ${ARGN})
  string(REPLACE ";" "|" files "${E_FILES}")
  add_custom_command(
    OUTPUT ${E_OUTPUT}
    COMMAND ${CMAKE_COMMAND} -DOUTPUT=${E_OUTPUT} -DHEADER=${E_HEADER} -DNAMESPACE=${E_NAMESPACE}
            "-DFILES=${files}" -P ${FAMC_EMBED_SCRIPT}
    DEPENDS ${E_FILES} ${FAMC_EMBED_SCRIPT}
    COMMENT "Embedding ${E_HEADER} assets"
    VERBATIM)
endfunction()
