<?xml version="1.0" encoding="UTF-8"?>
<!-- Must not generate: a member's struct is defined later in the table. -->
<syntax namespace="famc::bad">
  <struct name="S">
    <member name="later" type="Later"/>
  </struct>
  <struct name="Later">
    <field name="a" type="u8"/>
  </struct>
</syntax>
