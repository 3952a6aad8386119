<?xml version="1.0" encoding="UTF-8"?>
<!-- Must not generate: ranges are for integer fields. -->
<syntax namespace="famc::bad">
  <struct name="S">
    <field name="a" type="f32" max="1"/>
  </struct>
</syntax>
