<?xml version="1.0" encoding="UTF-8"?>
<!-- Must not generate: a count expression with an unclosed parenthesis. -->
<syntax namespace="famc::bad">
  <struct name="S">
    <field name="a" type="u8"/>
    <field name="b" type="u8" count="(a + 1"/>
  </struct>
</syntax>
