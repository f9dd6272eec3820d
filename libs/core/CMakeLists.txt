molten_library(core
  SOURCES src/error.cpp src/atomic_file.cpp src/progress.cpp src/blackbody.cpp
          src/peak_memory.cpp src/interrupt.cpp src/json_writer.cpp)
