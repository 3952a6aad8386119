<?xml version="1.0" encoding="UTF-8"?>
<!-- Must not generate: struct T takes two arguments, the member gives one. -->
<syntax namespace="famc::bad">
  <struct name="T">
    <param name="p"/>
    <param name="q"/>
    <field name="a" type="u8" cond="p and q"/>
  </struct>
  <struct name="S">
    <member name="t" type="T" args="1"/>
  </struct>
</syntax>
