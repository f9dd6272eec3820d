molten_test(test_image SOURCES test_image.cpp DEPS molten::image)
