<?xml version="1.0" encoding="UTF-8"?>
<!-- Must not generate: the XML is not well-formed (the <field> element is never closed). -->
<syntax namespace="famc::bad">
  <struct name="S">
    <field name="a" type="u8">
    <field name="b" type="u8"/>
  </struct>
</syntax>
