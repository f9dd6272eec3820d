# The scripts' shared helper (scripts/moltenlib.py) on its own: scene edits, atomic writes and
# the build lookup, with the system Python the scripts run with. Needs no build.
add_test(NAME scripts_moltenlib COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_moltenlib.py)
