# Host build of the project: the control core for both backends, the test programs, and (in later
# issues) the simulation, the planner and the board processes. The root of the CMake project is
# here because the repository's top level is fixed (Makefile, firmware/, host_sim/, ...); the
# top-level Makefile drives it: `make` configures build/host and builds, `make test` runs ctest.
cmake_minimum_required(VERSION 3.25)
project(wallbrace C CXX)

set(WB_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/.. CACHE INTERNAL "repository root")
get_filename_component(WB_ROOT ${WB_ROOT} ABSOLUTE)
set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(WB_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" ON)
set(WB_FW_BUILD "${WB_ROOT}/build/firmware" CACHE PATH "firmware build directory (make firmware)")
set(WB_PYTHON "${WB_ROOT}/.venv/bin/python" CACHE FILEPATH "project venv python")

add_compile_options(-Wall -Wextra -Werror -Wshadow)
if(WB_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

enable_testing()
add_subdirectory(${WB_ROOT}/firmware ${CMAKE_BINARY_DIR}/firmware)
add_subdirectory(common)
add_subdirectory(${WB_ROOT}/tests ${CMAKE_BINARY_DIR}/tests)

# Host-side components, each in its own folder with its own CMakeLists.txt.
foreach(component planner sim trial pil)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/CMakeLists.txt)
    add_subdirectory(${component})
  endif()
endforeach()
