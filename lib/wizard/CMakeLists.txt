# drivecal wizard (docs/wizard.md). GNU readline for the interactive prompts (libreadline-dev).
find_path(DRIVECAL_READLINE_INCLUDE_DIR readline/readline.h)
find_library(DRIVECAL_READLINE_LIBRARY readline)
if(NOT DRIVECAL_READLINE_INCLUDE_DIR OR NOT DRIVECAL_READLINE_LIBRARY)
  message(FATAL_ERROR "GNU readline not found: install libreadline-dev (scripts/setup.sh)")
endif()
drivecal_module(wizard
  SOURCES
    src/answers.cpp
    src/terminal.cpp
    src/readline_terminal.cpp
    src/wizard_state.cpp
    src/quality_gates.cpp
    src/live_impulse.cpp
    src/wizard.cpp
    src/wizard_command.cpp
  PUBLIC_DEPS drivecal::acquire drivecal::capture drivecal::core
  PRIVATE_DEPS drivecal::refit drivecal::frf drivecal::profile drivecal::hdf5 drivecal::lsv2client
               nlohmann_json::nlohmann_json ${DRIVECAL_READLINE_LIBRARY})
target_include_directories(drivecal_wizard PRIVATE ${DRIVECAL_READLINE_INCLUDE_DIR})
