<?xml version="1.0" encoding="UTF-8"?>
<!-- Must not generate: bits 6..8 do not fit in a u8. -->
<syntax namespace="famc::bad">
  <struct name="S">
    <field name="mask" type="u8">
      <bits name="a" pos="0" width="6"/>
      <bits name="b" pos="6" width="3"/>
    </field>
  </struct>
</syntax>
