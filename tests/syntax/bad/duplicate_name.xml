<?xml version="1.0" encoding="UTF-8"?>
<!-- Must not generate: two elements of a struct share a name. -->
<syntax namespace="famc::bad">
  <struct name="S">
    <field name="a" type="u8"/>
    <field name="a" type="u16"/>
  </struct>
</syntax>
