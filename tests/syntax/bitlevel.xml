<?xml version="1.0" encoding="UTF-8"?>
<!--
  A small syntax table for the unit tests of the generator and the visitors
  (tests/syntax_descriptor_test.cc). Big-endian by default, so that a type
  without a suffix reads most significant byte first; the tests give every
  expected byte by hand.
-->
<syntax namespace="famc::testsyntax" byte-order="big">

  <struct name="Golomb" doc="Exp-Golomb lists whose length the caller gives.">
    <param name="n"/>
    <field name="ue" type="ue(v)" count="n"/>
    <field name="se" type="se(v)" count="n"/>
  </struct>

  <struct name="BitFields" doc="u(n) across byte boundaries, bounded Exp-Golomb values and a wide u(n).">
    <field name="a" type="u(3)"/>
    <field name="b" type="u(10)"/>
    <field name="c" type="u(3)" max="5"/>
    <field name="e" type="ue(v)" max="6"/>
    <field name="f" type="se(v)" min="-3" max="3"/>
    <field name="wide" type="u(36)" format="hex8"/>
  </struct>

  <struct name="Words" doc="Every byte-aligned type, in both byte orders.">
    <field name="u8v" type="u8" format="hex2"/>
    <field name="i8v" type="i8"/>
    <field name="u16l" type="u16le" format="hex4"/>
    <field name="u16b" type="u16be" format="hex4"/>
    <field name="u16d" type="u16"/>
    <field name="i16l" type="i16le"/>
    <field name="i16b" type="i16be"/>
    <field name="u32l" type="u32le" format="hex8"/>
    <field name="u32b" type="u32be"/>
    <field name="i32l" type="i32le"/>
    <field name="i32b" type="i32be"/>
    <field name="f32l" type="f32le"/>
    <field name="f32b" type="f32be"/>
    <field name="f64l" type="f64le"/>
    <field name="f64b" type="f64be"/>
  </struct>

  <struct name="Record" doc="Fixed value, packed bits, a check, cond/default, ranges, counts, a payload.">
    <param name="maxLevel"/>
    <field name="magic" type="u16be" fixed="0xF00D" format="hex4"/>
    <field name="flags" type="u16le" format="hex4">
      <bits name="kind" pos="0" width="3" max="5"/>
      <bits name="level" pos="3" width="5" label="lvl"/>
      <bits name="hasExtra" pos="8" width="1" label="extra"/>
      <bits name="hasList" pos="9" width="1" label="list"/>
      <bits name="spare" pos="10" width="6" max="0" label=""/>
    </field>
    <check cond="level &lt;= maxLevel" rule="level must not exceed the caller's maxLevel"/>
    <field name="extra" type="u8" cond="hasExtra" default="level + 100"/>
    <field name="count" type="u8" min="1" max="8"/>
    <field name="used" type="u8" max="count"/>
    <field name="list" type="i16le" count="used * 2" cond="hasList"/>
    <field name="triple" type="u16be" count="3" max="1000"/>
    <field name="dataSize" type="u16le"/>
    <payload name="data" size="dataSize"/>
  </struct>

  <struct name="Item" doc="One element of a counted member; its parameter is its index.">
    <param name="pos"/>
    <field name="x" type="u8"/>
    <field name="y" type="i16be" min="-100" max="100"/>
    <check cond="x >= pos" element="x" id="ITEM-X" rule="an item's x must be at least its position"/>
  </struct>

  <struct name="Outer" doc="Counted, renamed and flattened members.">
    <field name="n" type="u8" max="16"/>
    <member name="item" type="Item" count="n" index="k" args="k" mark="item {k} of {n}"/>
    <member name="last" type="Item" args="n" trace="tail[n]"/>
    <member name="hidden" type="Item" args="0" trace=""/>
  </struct>

  <struct name="Box" doc="A container whose size field spans the whole struct.">
    <field name="tag" type="u32be" fixed="0x424F5821" format="hex8"/>
    <field name="boxSize" type="u32le" extent="struct"/>
    <field name="version" type="u(4)" max="2"/>
    <field name="level" type="u(4)"/>
    <member name="outer" type="Outer"/>
    <member name="rec" type="Record" args="level" cond="version >= 1"/>
    <field name="trailerSize" type="u8"/>
    <payload name="trailer" size="trailerSize"/>
  </struct>

  <struct name="Opt" doc="Nothing unconditional: its encoded size can be 0.">
    <param name="on"/>
    <field name="value" type="u8" cond="on"/>
  </struct>

  <struct name="Chunk">
    <field name="len" type="u8"/>
    <payload name="bytes" size="len"/>
  </struct>

  <struct name="Samples" doc="Counts read from the stream, bounded by the bytes present.">
    <field name="numSamples" type="u32le"/>
    <field name="samples" type="f32le" count="numSamples"/>
    <field name="numChunks" type="u32be"/>
    <member name="chunk" type="Chunk" count="numChunks"/>
    <field name="numOpts" type="u32be"/>
    <member name="opt" type="Opt" count="numOpts" args="0"/>
  </struct>

  <struct name="BigPayload" doc="A payload whose size is a 64-bit field.">
    <field name="size" type="u64le"/>
    <payload name="data" size="size"/>
  </struct>

  <struct name="Unaligned" doc="Byte-aligned elements after a bit field (the caller picks which): refused when read and when written.">
    <param name="which"/>
    <field name="bit" type="u(1)"/>
    <field name="word" type="u8" cond="which == 0"/>
    <field name="size" type="u(6)" cond="which == 1"/>
    <payload name="data" size="size" cond="which == 1"/>
    <cabac name="coded" args="which" cond="which == 2"/>
  </struct>

  <struct name="Coded" doc="A CABAC stream that carries no length: the reader asks a measurer.">
    <field name="n" type="u8"/>
    <cabac name="coded" args="n, 7"/>
  </struct>

  <struct name="OddExtent" doc="An extent over a struct that ends inside a byte.">
    <field name="size" type="u8" extent="struct"/>
    <field name="tail" type="u(3)"/>
  </struct>

  <struct name="Sized">
    <field name="innerSize" type="u8" extent="struct"/>
    <field name="value" type="u8"/>
  </struct>

  <struct name="Nested" doc="An extent inside an extent.">
    <field name="outerSize" type="u8" extent="struct"/>
    <member name="inner" type="Sized"/>
  </struct>

</syntax>
