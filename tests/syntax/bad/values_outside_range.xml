<?xml version="1.0" encoding="UTF-8"?>
<!-- An enumerated value outside the field's declared range. -->
<syntax namespace="t">
  <struct name="S">
    <field name="a" type="u8" max="3" values="0:zero 1 4:four"/>
  </struct>
</syntax>
