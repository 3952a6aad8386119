<?xml version="1.0" encoding="UTF-8"?>
<!-- Must not generate: two structs share a name. -->
<syntax namespace="famc::bad">
  <struct name="S">
    <field name="a" type="u8"/>
  </struct>
  <struct name="T">
  </struct>
  <struct name="S">
    <field name="b" type="u8"/>
  </struct>
</syntax>
