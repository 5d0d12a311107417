# ODE simulation of COMAN (host_sim/sim/README.md):
#   wb_sim      the library: URDF model, ODE bodies/joints/contacts, SEA emulation, stabilizer,
#               pushes, fall criterion, LCM state publisher
#   sim-bench   sim seconds per wall second of a 5 s push trial, default vs old setting, JSON
# Tests (ctest, tests/sim): sim_model, sim_freefall, sim_sea, sim_stand, sim_push, sim_lateral
# (the waist roll loop under lateral pushes, the sideways fall), sim_solver,
# sim_tree (TreeStep against dWorldStep), sim_friction (the friction fixed point where it stops
# short), sim_walls (walls at any yaw, several walls), sim_lcm.
find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)

if(NOT TARGET wb_lcmtypes_cpp)
  add_subdirectory(${WB_ROOT}/lcmtypes ${CMAKE_BINARY_DIR}/lcmtypes)
endif()

add_library(wb_sim STATIC
  src/config.cpp
  src/contact.cpp
  src/event_log.cpp
  src/fall.cpp
  src/ode_robot.cpp
  src/push.cpp
  src/robot_shapes.cpp
  src/sea.cpp
  src/simulator.cpp
  src/stabilizer.cpp
  src/state_publisher.cpp
  src/tree_step.cpp
  src/urdf_model.cpp)
target_include_directories(wb_sim PUBLIC include)
# TreeStep is small fixed-size Eigen arithmetic: at -O0 under ASan (the Debug test build) it ran
# 15x slower than ODE's prebuilt, optimized and unsanitized dWorldStep (sim-bench in that build:
# 0.07x against 1.09x real time), which slowed every trial test of make test (a sweep test timed
# out). Like ODE it is compiled optimized (-O2 in Debug, the build type's own otherwise) and
# without the sanitizers in every build type: 1.64-1.74x against 1.06x there (-O2 with the
# sanitizers: 0.73x). Its sanitizer run: sim_tree passed
# under ASan and UBSan at -O0 (2026-12-22, by hand: configure with this line removed).
set_source_files_properties(src/tree_step.cpp PROPERTIES
  COMPILE_OPTIONS "$<$<CONFIG:Debug>:-O2>;-fno-sanitize=all")
target_link_libraries(wb_sim PUBLIC Eigen3::Eigen PkgConfig::ODE PkgConfig::URDFDOM wb_lcmtypes_cpp)
target_compile_definitions(wb_sim PRIVATE
  WB_SIM_DEFAULT_MODEL="${WB_ROOT}/host_sim/models/coman/coman_2013-11-07_63aa576.urdf")

add_executable(sim-bench bench/sim_bench.cpp)
target_link_libraries(sim-bench wb_sim wb_cli)  # wb_cli: host_sim/trial
set_target_properties(sim-bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# Tests live in tests/sim (owned here, registered here: tests/CMakeLists.txt is the lead's).
set(WB_SIM_TESTS ${WB_ROOT}/tests/sim)
foreach(t model freefall sea stand push lateral solver tree friction walls lcm)
  add_executable(test_sim_${t} ${WB_SIM_TESTS}/test_sim_${t}.cpp)
  target_include_directories(test_sim_${t} PRIVATE ${WB_ROOT}/tests/support)
  target_link_libraries(test_sim_${t} wb_sim)
  add_test(NAME sim_${t} COMMAND test_sim_${t})
  set_tests_properties(sim_${t} PROPERTIES TIMEOUT 300 LABELS sim)
endforeach()
# sim_tree steps dWorldStep beside TreeStep for 6300 steps: 100 s of CPU under ASan, measured
# 415 s of wall time on the loaded 2-core machine.
set_tests_properties(sim_tree PROPERTIES TIMEOUT 1200)
target_link_libraries(test_sim_lcm wb_lcmtypes_c)
target_compile_definitions(test_sim_model PRIVATE
  WB_SIM_TEST_MODEL="${WB_ROOT}/host_sim/models/coman/coman_2013-11-07_63aa576.urdf")

# Every `make bench` script at its smallest size, in a Release tree of its own (the bench
# programs are measured without sanitizers): it runs and its numbers are finite; no timing.
add_test(NAME bench_smoke
         COMMAND ${WB_PYTHON} -m pytest -q ${WB_SIM_TESTS}/test_bench_scripts.py)
set_tests_properties(bench_smoke PROPERTIES
  ENVIRONMENT "WB_ROOT=${WB_ROOT};WB_FW_BUILD=${WB_FW_BUILD};BENCH_BUILD=${CMAKE_BINARY_DIR}/bench-smoke"
  TIMEOUT 2400 LABELS bench)
