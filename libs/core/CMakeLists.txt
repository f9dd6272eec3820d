molten_library(core
  SOURCES src/error.cpp src/atomic_file.cpp src/progress.cpp src/cli.cpp src/blackbody.cpp
          src/peak_memory.cpp src/interrupt.cpp
  PUBLIC_DEPS CLI11::CLI11)
