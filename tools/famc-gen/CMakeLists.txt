add_executable(famc-gen famc_gen.cc)
target_link_libraries(famc-gen PRIVATE pugixml::pugixml fmt::fmt)
