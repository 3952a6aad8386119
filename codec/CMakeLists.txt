add_library(famc_codec
  status.cc
  famc_stream.cc
  trace_tsv.cc
  demo_stream.cc
  io/file_io.cc
  mesh/vrml_reader.cc mesh/mesh_io.cc
  syntax/visitors.cc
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
  famc_trace.cc
  block_trace.cc)
famc_generate_syntax(famc_codec TABLE ${PROJECT_SOURCE_DIR}/syntax/famc.xml NAME famc_syntax)
target_include_directories(famc_codec PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(famc_codec PUBLIC fmt::fmt)
target_link_libraries(famc_codec PRIVATE draco::draco)
