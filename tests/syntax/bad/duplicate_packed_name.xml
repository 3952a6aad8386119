<?xml version="1.0" encoding="UTF-8"?>
<!-- Must not generate: a field has the name of an earlier packed field. -->
<syntax namespace="famc::bad">
  <struct name="S">
    <field name="mask" type="u8">
      <bits name="on" pos="0" width="1"/>
    </field>
    <field name="mask" type="u8"/>
  </struct>
</syntax>
