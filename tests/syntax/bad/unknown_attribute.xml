<?xml version="1.0" encoding="UTF-8"?>
<!-- Must not generate: <field> has no 'size' attribute (that is <payload>'s). -->
<syntax namespace="famc::bad">
  <struct name="S">
    <field name="a" type="u8" size="4"/>
  </struct>
</syntax>
