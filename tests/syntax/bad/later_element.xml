<?xml version="1.0" encoding="UTF-8"?>
<!-- Must not generate: a cond names an element that comes after it. -->
<syntax namespace="famc::bad">
  <struct name="S">
    <field name="a" type="u8" cond="b > 0"/>
    <field name="b" type="u8"/>
  </struct>
</syntax>
