molten_library(core
  SOURCES src/error.cpp src/atomic_file.cpp src/progress.cpp src/cli.cpp src/blackbody.cpp
  PUBLIC_DEPS CLI11::CLI11)
