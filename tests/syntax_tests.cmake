# Unit tests of descriptors, visitors and the generator (included from tests/CMakeLists.txt).

# Descriptors, range checks, writer, sizer and trace, on the bit-level test table and on the
# FAMC table.
famc_test(syntax_descriptor_test SOURCES syntax_descriptor_test.cc LIBS GTest::gmock)
famc_generate_syntax(syntax_descriptor_test
  TABLE ${CMAKE_CURRENT_SOURCE_DIR}/syntax/bitlevel.xml NAME bitlevel_syntax DIR tests/syntax)

# famc-gen on tables that must not generate: each fails for one reason, reported as
# "<table>.xml:<line>: error: <what>". The expected message pins the reason and the line, so
# that a table failing for another reason fails its test.
set(_famc_gen_out ${CMAKE_CURRENT_BINARY_DIR}/famc_gen_tests)
file(MAKE_DIRECTORY ${_famc_gen_out})

function(famc_gen_rejects table line message)
  add_test(NAME famc_gen.rejects.${table}
    COMMAND $<TARGET_FILE:famc-gen> ${CMAKE_CURRENT_SOURCE_DIR}/syntax/bad/${table}.xml
            ${_famc_gen_out}/${table}.h ${_famc_gen_out}/${table}.cc)
  set_tests_properties(famc_gen.rejects.${table} PROPERTIES
    PASS_REGULAR_EXPRESSION "/${table}\\.xml:${line}: error: ${message}")
endfunction()

famc_gen_rejects(malformed 7 "XML: Start-end tags mismatch")
famc_gen_rejects(unknown_attribute 5 "<field> has no attribute 'size'")
famc_gen_rejects(unknown_type 6 "field 'b' has unknown type 'u24'")
famc_gen_rejects(undefined_name 6
  "field 'b' count: 'numberOfB' is not an earlier element, a parameter or an index of struct S")
famc_gen_rejects(later_element 5
  "'a' cond: 'b' is not an earlier element, a parameter or an index of struct S in 'b > 0'")
famc_gen_rejects(struct_used_before_definition 5
  "member 'later': struct 'Later' is not defined earlier in the table")
famc_gen_rejects(duplicate_name 6 "'a' is defined twice in struct S")
famc_gen_rejects(duplicate_packed_name 8 "'mask' is defined twice in struct S")
famc_gen_rejects(duplicate_struct 9 "struct 'S' is defined twice")
famc_gen_rejects(overlapping_bits 7 "bits 'b' overlap bits 'a'")
famc_gen_rejects(bits_outside_container 7 "bits 'b' need pos and width inside the 8-bit field")
famc_gen_rejects(wrong_arg_count 10 "member 't': struct T takes 2 argument\\(s\\), 1 given")
famc_gen_rejects(bad_expression 6 "field 'b' count: unbalanced '\\(' in '\\(a \\+ 1'")
famc_gen_rejects(default_without_cond 5
  "field 'a': a default only applies to a field with a cond")
famc_gen_rejects(min_max_on_float 5 "field 'a': min/max are for integer fields")

# And a good table generates.
add_test(NAME famc_gen.accepts.bitlevel
  COMMAND $<TARGET_FILE:famc-gen> ${CMAKE_CURRENT_SOURCE_DIR}/syntax/bitlevel.xml
          ${_famc_gen_out}/bitlevel.h ${_famc_gen_out}/bitlevel.cc)
famc_gen_rejects(values_outside_range 5 "field 'a': value 4 is outside \\[0, 3\\]")
