<?xml version="1.0" encoding="UTF-8"?>
<!-- Must not generate: bits 2..3 belong to two sub-fields. -->
<syntax namespace="famc::bad">
  <struct name="S">
    <field name="mask" type="u8">
      <bits name="a" pos="0" width="3"/>
      <bits name="b" pos="2" width="2"/>
    </field>
  </struct>
</syntax>
