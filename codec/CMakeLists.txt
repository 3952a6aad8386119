add_library(famc_codec
  status.cc
  famc_stream.cc
  trace/trace_tsv.cc
  demo_stream.cc
  invalid_streams.cc
  io/file_io.cc io/float_text.cc io/temporary_file.cc
  mesh/static_mesh.cc mesh/animation.cc
  mesh/mesh_io.cc mesh/animation_io.cc mesh/synthetic_animation.cc
  mesh/formats/format_util.cc mesh/formats/point_cache.cc
  mesh/formats/vrml_reader.cc mesh/formats/vrml.cc mesh/formats/off.cc mesh/formats/obj.cc
  mesh/formats/ply.cc mesh/formats/draco.cc mesh/formats/pc2.cc mesh/formats/mdd.cc
  mesh/formats/canonical_text.cc mesh/formats/mesh_frames.cc
  io/base64.cc
  syntax/visitors.cc
  decoder/md5.cc decoder/symbols.cc decoder/diagnostics.cc
  decoder/temporal_dct.cc decoder/integer_lifting.cc decoder/scalable_residuals.cc
  decoder/global_motion.cc decoder/skinning_model.cc decoder/vertex_traversal.cc
  decoder/normal_prediction.cc decoder/motion_compensation.cc decoder/segment_decoder.cc decoder/decoder.cc
  decoder/level_of_detail.cc
  decoder/limits.cc
  decoder/decoded_output.cc
  ld/connectivity.cc
  ld/simplification.cc
  ld/base_traversal.cc
  ld/layered_decomposition.cc
  entropy/cabac_tables.cc
  entropy/partition_coder.cc
  entropy/weights_coder.cc
  entropy/normal_predictor_coder.cc
  entropy/residual_coder.cc
  entropy/vx3_coder.cc
  entropy/ld_side_info_coder.cc
  ld/ld_frame_buffer.cc
  ld/ld_segment_layers.cc
  ld/ld_reconstruction.cc
  ld/ld_nonlinear_batch.cc
  coverage/coverage.cc
  coverage/syntax_coverage.cc
  coverage/stream_coverage.cc
  trace/famc_trace.cc
  validate/validator.cc
  validate/rules.cc
  trace/block_trace.cc
  encoder/residual_unit_encoder.cc
  encoder/bounded_quantisation.cc
  encoder/segment_encoder.cc
  encoder/encoder.cc
  encoder/ld_encoder.cc
  encoder/ld_frame_prediction.cc
  encoder/ld_motion_fit.cc
  encoder/motion_segmentation.cc
  encoder/animation_weights.cc
  encoder/named_options.cc)
target_sources(famc_codec PRIVATE metrics/metrics.cc)
target_sources(famc_codec PRIVATE mesh/gltf_writer.cc mesh/draco_frames.cc mesh/meshopt_frames.cc)
target_sources(famc_codec PRIVATE famc.cc)
target_sources(famc_codec PRIVATE inspect/segment_costs.cc)
set_source_files_properties(famc.cc PROPERTIES COMPILE_DEFINITIONS FAMC_VERSION_STRING="${PROJECT_VERSION}")
famc_generate_syntax(famc_codec TABLE ${PROJECT_SOURCE_DIR}/syntax/famc.xml NAME famc_syntax)
target_include_directories(famc_codec PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(famc_codec PUBLIC fmt::fmt)
target_link_libraries(famc_codec PRIVATE draco::draco)
target_link_libraries(famc_codec PRIVATE meshoptimizer::meshoptimizer)
target_link_libraries(famc_codec PRIVATE Eigen3::Eigen)
# The decoder reproduces the reference software's float32 results bit for bit: a multiply and
# an add must never be fused, whatever -march says.
get_target_property(_famc_decoder_sources famc_codec SOURCES)
list(FILTER _famc_decoder_sources INCLUDE REGEX "^(decoder|encoder|ld)/")
set_source_files_properties(${_famc_decoder_sources} PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
