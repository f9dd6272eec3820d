molten_test(test_render
  SOURCES test_parser.cpp test_bxdf.cpp test_render.cpp test_image.cpp
  DEPS molten::render TBB::tbb)
target_include_directories(test_render PRIVATE ${MOLTEN_RENDER_INTERNAL_DIR})
