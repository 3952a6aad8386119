<?xml version="1.0" encoding="UTF-8"?>
<!-- Must not generate: there is no 24-bit byte-aligned type (u(24) is the bit-level one). -->
<syntax namespace="famc::bad">
  <struct name="S">
    <field name="a" type="u8"/>
    <field name="b" type="u24"/>
  </struct>
</syntax>
