<?xml version="1.0" encoding="UTF-8"?>
<!-- Must not generate: a count names no element, parameter or index of the struct. -->
<syntax namespace="famc::bad">
  <struct name="S">
    <field name="numberOfA" type="u8"/>
    <field name="b" type="u8" count="numberOfB"/>
  </struct>
</syntax>
