find_package(Imath REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(PNG REQUIRED)

# OpenEXR and libpng stay private: image.h names only molten and standard types.
molten_library(image
  SOURCES src/image_io.cpp src/image_tools.cpp
  PUBLIC_DEPS molten::core
  PRIVATE_DEPS OpenEXR::OpenEXR Imath::Imath PNG::PNG)
