<?xml version="1.0" encoding="UTF-8"?>
<!-- Must not generate: a default is for a field that a cond can leave out. -->
<syntax namespace="famc::bad">
  <struct name="S">
    <field name="a" type="u8" default="3"/>
  </struct>
</syntax>
