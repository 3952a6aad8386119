<?xml version="1.0" encoding="UTF-8"?>
<!--
  The FAMC animation-segment syntax as the MPEG reference software writes it
  (little-endian host-order fields). The single source of truth: the generator
  (tools/famc-gen) turns this table into the structs and the one visit body per
  structure that reads, writes, traces and sizes a stream. Element names are
  the reference trace's names. The schema is described in syntax/README.md.
-->
<syntax namespace="famc::syntax" byte-order="little">

  <struct name="CabacBlock" doc="A byte count and that many bytes holding one self-contained arithmetic-coded stream.">
    <field name="cabac_size" type="i32" min="1" doc="Bytes of the CABAC stream that follows."/>
    <payload name="bytes" size="cabac_size"/>
  </struct>

  <struct name="ScalableResiduals" doc="Header of a ScalableResiduals unit (frequency-band layering), optionally followed directly by its first layers.">
    <param name="inlineLayers" doc="How many of its coded layers follow the header directly (global motion and affine transforms: 1; residuals: 0, their layers come interleaved later)."/>
    <field name="nbits" type="u8" max="31" doc="Quantisation bits; 0 means the unit carries no data."/>
    <field name="max" type="f32" count="3" cond="nbits > 0" doc="Per component: DCT, max abs coefficient; lifting, max of the signal."/>
    <field name="min" type="f32" count="3" cond="nbits > 0" doc="Per component: DCT, 0 (unused); lifting, min of the signal."/>
    <field name="NMaxLayers" type="u8" min="1" cond="nbits > 0" default="0" doc="Number of frequency bands."/>
    <field name="NLayers" type="u8" min="0" max="NMaxLayers" cond="nbits > 0" default="0" doc="Number of bands actually coded."/>
    <member name="layer" type="CabacBlock" count="min(NLayers, inlineLayers)" index="l"/>
  </struct>

  <struct name="Partition" doc="Vertex-to-cluster partition, run-length coded with CABAC.">
    <field name="numberOfClusters" type="i32" min="1" doc="K, the number of vertex clusters."/>
    <member name="coded" type="CabacBlock" trace=""/>
  </struct>

  <struct name="Weights" doc="Animation weights: filter, cluster adjacency and bit-planes, one CABAC stream.">
    <field name="nbits" type="u8" min="1" max="31" doc="Bits per quantised weight (the encoder uses 16)."/>
    <field name="minw" type="f32"/>
    <field name="maxw" type="f32"/>
    <member name="coded" type="CabacBlock" trace=""/>
  </struct>

  <struct name="ResidualLayer" doc="Layer l of the coordinate, normal and colour residuals, interleaved as the reference decoder reads them.">
    <param name="l"/>
    <param name="hasCoord"/>
    <param name="hasNormal"/>
    <param name="hasColor"/>
    <member name="coord" type="CabacBlock" cond="hasCoord" trace="coordResiduals.layer[l]"/>
    <member name="normal" type="CabacBlock" cond="hasNormal" trace="normalResiduals.layer[l]"/>
    <member name="color" type="CabacBlock" cond="hasColor" trace="colorResiduals.layer[l]"/>
  </struct>

  <struct name="LiftLDQuant" doc="Dequantisation parameters of one attribute for lifting + LD (transformType 3).">
    <field name="nBits" type="u8" min="1" max="31"/>
    <field name="max" type="f32" count="3"/>
    <field name="min" type="f32" count="3"/>
  </struct>

  <struct name="LiftLDHeader" doc="Quantisation header before the LD segment in transformType 3.">
    <param name="hasCoord"/>
    <param name="hasNormal"/>
    <param name="hasColor"/>
    <member name="coord" type="LiftLDQuant" cond="hasCoord"/>
    <member name="normal" type="LiftLDQuant" cond="hasNormal"/>
    <member name="color" type="LiftLDQuant" cond="hasColor"/>
  </struct>

  <struct name="LDFrame" doc="One frame of the layered-decomposition codec, in coding order.">
    <param name="j" doc="Index of the frame in decoding order."/>
    <field name="frameNumberOffsetDis" type="i8" doc="Display index minus the previous coded frame's display index."/>
    <field name="mask16" type="u16" format="hex4">
      <bits name="frameType" pos="0" width="2" max="2" values="0:I 1:P 2:B" label="frameType" doc="0 I, 1 P, 2 B."/>
      <bits name="refFrameNumberOffsetDec0" pos="2" width="7" label="refOffsetDec0" doc="First reference: this many frames earlier in decoding order."/>
      <bits name="refFrameNumberOffsetDec1" pos="9" width="7" label="refOffsetDec1" doc="Second reference (B frames)."/>
    </field>
    <check cond="frameType == 0 or (refFrameNumberOffsetDec0 >= 1 and refFrameNumberOffsetDec0 &lt;= j)"
           rule="a P or B frame's refFrameNumberOffsetDec0 must name an earlier frame in decoding order"/>
    <check cond="frameType != 2 or (refFrameNumberOffsetDec1 >= 1 and refFrameNumberOffsetDec1 &lt;= j)"
           rule="a B frame's refFrameNumberOffsetDec1 must name an earlier frame in decoding order"/>
    <field name="predModes16" type="u16" format="hex4">
      <bits name="coordPredMode" pos="0" width="4" max="4" values="0:delta 1:linear 2:non-linear 3:per-vertex-linear|non-linear 4:per-vertex-linear|delta" label="coord" doc="0 delta, 1 linear, 2 non-linear, 3 per-vertex {1,2}, 4 per-vertex {1,0}."/>
      <bits name="normalPredMode" pos="4" width="4" max="4" values="0:delta 1:linear 2:non-linear 3:per-vertex-linear|non-linear 4:per-vertex-linear|delta" label="normal"/>
      <bits name="colorPredMode" pos="8" width="4" max="4" values="0:delta 1:linear 2:non-linear 3:per-vertex-linear|non-linear 4:per-vertex-linear|delta" label="color"/>
      <bits name="otherPredMode" pos="12" width="4" label="other"/>
    </field>
    <field name="bufSize" type="u32"/>
    <payload name="buffer" size="bufSize" doc="Vx3 blocks: for each coded spatial layer, for each animated attribute (CABAC streams without lengths)."/>
  </struct>

  <struct name="LDSegment" doc="Layered decomposition (transformType 2, 3, 4): segment header, then every frame in coding order.">
    <param name="hasCoord"/>
    <param name="hasNormal"/>
    <param name="hasColor"/>
    <param name="numberOfCodedFrames"/>
    <param name="inheritedDecomposedLayers" doc="numberOfDecomposedLayers of the last earlier LD segment of the stream, 0 if none."/>
    <field name="mask" type="u8" format="hex2">
      <bits name="newLayeredDecompositionNeeded" pos="0" width="1" label="newLayeredDecompositionNeeded"/>
      <bits name="layeredDecompositionIsEncoded" pos="1" width="1" label="layeredDecompositionIsEncoded"/>
      <bits name="reserved" pos="2" width="6" max="0" doc="Not defined; written as 0."/>
    </field>
    <check cond="newLayeredDecompositionNeeded or inheritedDecomposedLayers > 0"
           rule="the segment reuses the previous layered decomposition, but no earlier LD segment defined one"/>
    <field name="numberOfDecomposedLayers" type="u32" min="1" max="16" cond="newLayeredDecompositionNeeded" default="inheritedDecomposedLayers"/>
    <field name="compressedPartitionBufferSize" type="u32" cond="newLayeredDecompositionNeeded and layeredDecompositionIsEncoded"/>
    <payload name="compressedPartitionBuffer" size="compressedPartitionBufferSize" cond="newLayeredDecompositionNeeded and layeredDecompositionIsEncoded" doc="Vertex-to-layer RLE, one CABAC stream."/>
    <field name="simplificationModeBufferSize" type="u32" cond="newLayeredDecompositionNeeded and layeredDecompositionIsEncoded"/>
    <payload name="simplificationModeBuffer" size="simplificationModeBufferSize" cond="newLayeredDecompositionNeeded and layeredDecompositionIsEncoded" doc="For layer L-1 down to 1, one CABAC stream of simplification modes, concatenated."/>
    <field name="numberOfEncodedLayers" type="u32" min="1" max="numberOfDecomposedLayers"/>
    <field name="coordsQuantizationStep" type="f64" cond="hasCoord"/>
    <field name="normalsQuantizationStep" type="f64" cond="hasNormal"/>
    <field name="colorsQuantizationStep" type="f64" cond="hasColor"/>
    <member name="frame" type="LDFrame" count="numberOfCodedFrames" index="j" args="j" trace="frame" mark="LD frame (decoding order {j})"/>
  </struct>

  <struct name="Vx3Block" doc="One attribute of one spatial layer inside an LD frame buffer. The CABAC streams carry no length: their extent is found by decoding them (args: what the decoder needs).">
    <param name="nValues" doc="Vertices of the spatial layer."/>
    <param name="hasPredBits" doc="The attribute's prediction mode is 3 or 4."/>
    <field name="sigMapInitProb" type="u8" min="0" max="127" doc="Context initialisation value of the significance stream."/>
    <cabac name="sigMapAndSigns" args="nValues, sigMapInitProb" doc="A significance bin per value (v, then x y z), then a bypass sign per significant value, then terminate."/>
    <field name="absInitProb" type="u8" min="0" max="127"/>
    <field name="numberOfAbsValuesBitPlanes" type="u8" min="0" max="31" doc="Bits of the largest magnitude."/>
    <cabac name="absValuesMinusOne" args="absInitProb, numberOfAbsValuesBitPlanes" doc="Bit-planes of |r|-1, MSB first, over the significant values."/>
    <field name="bitsInitProb" type="u8" min="0" max="127" cond="hasPredBits"/>
    <cabac name="predBits" cond="hasPredBits" args="nValues, bitsInitProb" doc="One bin per vertex: 1 = linear predictor."/>
  </struct>

  <struct name="LDLayerBuffer" path="LD.frame.layer" doc="The part of an LD frame buffer that codes one spatial layer: a Vx3 block per animated attribute.">
    <param name="nValues"/>
    <param name="hasCoord"/>
    <param name="hasNormal"/>
    <param name="hasColor"/>
    <param name="coordPredBits"/>
    <param name="normalPredBits"/>
    <param name="colorPredBits"/>
    <member name="coord" type="Vx3Block" cond="hasCoord" args="nValues, coordPredBits"/>
    <member name="normal" type="Vx3Block" cond="hasNormal" args="nValues, normalPredBits"/>
    <member name="color" type="Vx3Block" cond="hasColor" args="nValues, colorPredBits"/>
  </struct>

  <struct name="AnimationSegment" doc="One animation segment (access unit). A FAMC stream is a plain concatenation of them.">
    <param name="inheritedDecomposedLayers" doc="numberOfDecomposedLayers of the last earlier LD segment of the stream, 0 if none."/>
    <field name="startCode" type="u32" fixed="0x000001F0" format="hex8"/>
    <field name="animationSegmentSize" type="u32" min="8" extent="struct" doc="Bytes of the whole segment, these 8 included."/>
    <field name="staticMeshDecodingType" type="u8" max="0" doc="0: the static mesh (frame 0) comes from the scene, outside the stream."/>
    <field name="mask" type="u8" format="hex2">
      <bits name="isCoordAnimated" pos="0" width="1" label="coord"/>
      <bits name="isNormalAnimated" pos="1" width="1" label="normal"/>
      <bits name="isColorAnimated" pos="2" width="1" label="color"/>
      <bits name="isOtherAttributeAnimated" pos="3" width="1" max="0" label="other" doc="No decoding process is defined for other attributes."/>
      <bits name="transformType" pos="4" width="3" max="4" values="0:lifting 1:DCT 2:LD 3:lifting+LD 4:DCT+LD" label="transformType" doc="0 lifting, 1 DCT, 2 LD, 3 lifting+LD, 4 DCT+LD."/>
      <bits name="isInterpolationNeeded" pos="7" width="1" max="0" label="interpolation" doc="Never set; no decoding process is defined."/>
    </field>
    <field name="maskPred" type="u8" max="3" values="0:delta 1:skinning 2:tangent-skinning 3:per-normal" doc="Normal predictor: 0 delta, 1 skinning, 2 tangent skinning, 3 per normal."/>
    <field name="numberOfFrames" type="u32" min="2" doc="Frames of the segment, frame 0 (the static mesh) included."/>
    <field name="timeFrame" type="u32" count="numberOfFrames - 1" doc="Key times of frames 1..numberOfFrames-1, in ms."/>
    <member name="globalMotion" type="ScalableResiduals" args="1" cond="isCoordAnimated"/>
    <member name="partition" type="Partition" cond="isCoordAnimated"/>
    <member name="affineTransforms" type="ScalableResiduals" args="1" cond="isCoordAnimated"/>
    <member name="weights" type="Weights" cond="isCoordAnimated"/>
    <member name="normalPredictors" type="CabacBlock" cond="isNormalAnimated and maskPred == 3"/>
    <member name="coordResiduals" type="ScalableResiduals" args="0" cond="isCoordAnimated and transformType &lt;= 1"/>
    <member name="normalResiduals" type="ScalableResiduals" args="0" cond="isNormalAnimated and transformType &lt;= 1"/>
    <member name="colorResiduals" type="ScalableResiduals" args="0" cond="isColorAnimated and transformType &lt;= 1"/>
    <!-- The residual layers are read in the coordinate unit's layer loop; without animated
         coordinates that unit keeps the reference decoder's default of 3 layers. -->
    <check cond="normalResiduals.NLayers &lt;= (isCoordAnimated ? coordResiduals.NLayers : 3)" element="normalResiduals.NLayers"
           rule="normalResiduals.NLayers must not exceed the coordinate unit's layer count (coordResiduals.NLayers, or 3 without animated coordinates): the residual layers are read in its loop"/>
    <check cond="colorResiduals.NLayers &lt;= (isCoordAnimated ? coordResiduals.NLayers : 3)" element="colorResiduals.NLayers"
           rule="colorResiduals.NLayers must not exceed the coordinate unit's layer count (coordResiduals.NLayers, or 3 without animated coordinates): the residual layers are read in its loop"/>
    <member name="residualLayer" type="ResidualLayer" count="transformType &lt;= 1 ? (isCoordAnimated ? coordResiduals.NLayers : 3) : 0" index="l" trace=""
            args="l, isCoordAnimated, isNormalAnimated and l &lt; normalResiduals.NLayers, isColorAnimated and l &lt; colorResiduals.NLayers"/>
    <member name="liftLD" type="LiftLDHeader" cond="transformType == 3"
            args="isCoordAnimated, isNormalAnimated, isColorAnimated"/>
    <member name="LD" type="LDSegment" cond="transformType >= 2"
            args="isCoordAnimated, isNormalAnimated, isColorAnimated, numberOfFrames - 1, inheritedDecomposedLayers"/>
  </struct>

</syntax>
