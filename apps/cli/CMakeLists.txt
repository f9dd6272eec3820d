# The frame every tool of apps/ and bench/ runs in (CLI11 parsing, one mapping from failures to
# exit codes): linked into the executables only, so that no library carries CLI11. Not installed.
find_package(CLI11 REQUIRED)

add_library(molten_cli STATIC src/run_tool.cpp)
add_library(molten::cli ALIAS molten_cli)
target_include_directories(molten_cli PUBLIC include)
target_link_libraries(molten_cli PUBLIC molten::core CLI11::CLI11)
molten_target_defaults(molten_cli)
