# LCM message types of the project (package wallbrace), generated at build time with lcm-gen
# into the build tree: C (library wb_lcmtypes_c), C++ (header-only target wb_lcmtypes_cpp) and
# Python (package directory ${WB_LCMTYPES_PYTHON_DIR}/wallbrace, on PYTHONPATH for tests).
# Debian's LCM 1.3.1 ships no CMake package (no lcm_wrap_types): pkg-config + custom commands.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
find_program(LCM_GEN lcm-gen REQUIRED)

set(WB_LCM_TYPES robot_state_t push_event_t trial_config_t arm_plan_t alpha_t planner_event_t
                 planner_status_t)
set(gen ${CMAKE_CURRENT_BINARY_DIR})
set(WB_LCMTYPES_PYTHON_DIR ${gen}/python CACHE INTERNAL "generated LCM Python package root")

set(c_sources "")
set(outputs "")
set(inputs "")
foreach(t ${WB_LCM_TYPES})
  list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/${t}.lcm)
  list(APPEND c_sources ${gen}/c/wallbrace_${t}.c)
  list(APPEND outputs ${gen}/c/wallbrace_${t}.c ${gen}/c/wallbrace_${t}.h
                      ${gen}/cpp/wallbrace/${t}.hpp ${gen}/python/wallbrace/${t}.py)
endforeach()

# One command for all types: lcm-gen writes the Python package __init__.py across them.
add_custom_command(
  OUTPUT ${outputs} ${gen}/python/wallbrace/__init__.py
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}/c ${gen}/cpp ${gen}/python
  COMMAND ${CMAKE_COMMAND} -E remove -f ${gen}/python/wallbrace/__init__.py
  COMMAND ${LCM_GEN} -c --c-cpath ${gen}/c --c-hpath ${gen}/c
                     -x --cpp-std c++11 --cpp-hpath ${gen}/cpp
                     -p --ppath ${gen}/python ${inputs}
  DEPENDS ${inputs}
  COMMENT "lcm-gen: wallbrace types (C, C++, Python)"
  VERBATIM)
add_custom_target(wb_lcmtypes_gen DEPENDS ${outputs} ${gen}/python/wallbrace/__init__.py)

add_library(wb_lcmtypes_c STATIC ${c_sources})
target_include_directories(wb_lcmtypes_c SYSTEM PUBLIC ${gen}/c)
target_link_libraries(wb_lcmtypes_c PUBLIC PkgConfig::LCM)
# Generated code is not ours to fix: no -Werror on it.
target_compile_options(wb_lcmtypes_c PRIVATE -Wno-error -w)
add_dependencies(wb_lcmtypes_c wb_lcmtypes_gen)

add_library(wb_lcmtypes_cpp INTERFACE)
target_include_directories(wb_lcmtypes_cpp SYSTEM INTERFACE ${gen}/cpp)
target_link_libraries(wb_lcmtypes_cpp INTERFACE PkgConfig::LCM)
add_dependencies(wb_lcmtypes_cpp wb_lcmtypes_gen)
