# `cmake --install`: the library famc_codec as the imported target famc::famc (find_package(famc)),
# every header of codec/ and the generated syntax headers under include/famc (included as
# "codec/famc.h", as in this tree), the package config, and the famc command line.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(FAMC_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/famc)

add_library(famc::famc ALIAS famc_codec)
set_target_properties(famc_codec PROPERTIES EXPORT_NAME famc)
target_include_directories(famc_codec PUBLIC $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/famc>)

install(TARGETS famc_codec EXPORT famcTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS famc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/codec/ ${CMAKE_BINARY_DIR}/generated/codec/
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/famc/codec
        FILES_MATCHING PATTERN "*.h" PATTERN "*.def")  # .def: X-macro lists headers include
install(EXPORT famcTargets NAMESPACE famc:: DESTINATION ${FAMC_INSTALL_CMAKEDIR})

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/famcConfig.cmake.in
                              ${CMAKE_BINARY_DIR}/famcConfig.cmake
                              INSTALL_DESTINATION ${FAMC_INSTALL_CMAKEDIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/famcConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/famcConfig.cmake ${CMAKE_BINARY_DIR}/famcConfigVersion.cmake
        DESTINATION ${FAMC_INSTALL_CMAKEDIR})
