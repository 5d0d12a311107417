# Lockstep trial runner (host_sim/trial/README.md): the simulation closed around the joint boards.
#   wb_trial   Lockstep (sim <-> PlantLink <-> CanMaster, one tick at a time), RobotBusSync,
#              TrajectoryWriter
#   wb-sim     the executable (--help), in ${CMAKE_BINARY_DIR}/bin
# Tests (ctest label sim, sources in tests/sim): sim_lockstep (C++), pytest_sim_vcan (in-process
# against vcan in the QEMU guest; label vcan too).
if(NOT TARGET wb_sim)
  message(FATAL_ERROR "host_sim/trial needs host_sim/sim (list sim before trial)")
endif()

# wb_cli: the command-line conventions (CLI11, the JSON number grammar) of every host program,
# also linked by planner-solve, planner-bench and sim-bench.
find_package(CLI11 2.1 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
add_library(wb_cli STATIC src/cli.cpp)
target_include_directories(wb_cli PUBLIC include)
target_link_libraries(wb_cli PUBLIC CLI11::CLI11 nlohmann_json::nlohmann_json)

add_library(wb_trial STATIC src/hand_force.cpp src/lean_estimator.cpp src/lockstep.cpp src/lossy_bus.cpp src/planner_node.cpp
            src/summary.cpp src/wall_spec.cpp)
target_include_directories(wb_trial PUBLIC include)
target_link_libraries(wb_trial PUBLIC wb_sim wb_host_can wb_planner wb_lcmtypes_cpp wb_cli)

foreach(tool wb-sim wb-planner)
  string(REPLACE "-" "_" src ${tool})
  add_executable(${tool} src/${src}_main.cpp)
  target_link_libraries(${tool} wb_trial wb_socketcan)
  set_target_properties(${tool} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endforeach()

set(WB_TRIAL_TESTS ${WB_ROOT}/tests/sim)
add_executable(test_lossy_bus ${WB_TRIAL_TESTS}/test_lossy_bus.cpp)
target_include_directories(test_lossy_bus PRIVATE ${WB_ROOT}/tests/support)
target_link_libraries(test_lossy_bus wb_trial)
add_test(NAME trial_lossy_bus COMMAND test_lossy_bus)
set_tests_properties(trial_lossy_bus PROPERTIES TIMEOUT 60 LABELS sim)

# wb-sim's --extra-wall SPEC parser (wall_spec.hpp): good specs, every bad key named.
add_executable(test_wall_spec ${WB_TRIAL_TESTS}/test_wall_spec.cpp)
target_include_directories(test_wall_spec PRIVATE ${WB_ROOT}/tests/support)
target_link_libraries(test_wall_spec wb_trial)
add_test(NAME sim_wall_spec COMMAND test_wall_spec)
set_tests_properties(sim_wall_spec PROPERTIES TIMEOUT 60 LABELS sim)

add_executable(test_sim_lockstep ${WB_TRIAL_TESTS}/test_sim_lockstep.cpp)
target_include_directories(test_sim_lockstep PRIVATE ${WB_ROOT}/tests/support)
target_link_libraries(test_sim_lockstep wb_trial)
add_test(NAME sim_lockstep COMMAND test_sim_lockstep)
set_tests_properties(sim_lockstep PROPERTIES TIMEOUT 120 LABELS sim)

# In-process against vcan (QEMU guest where the kernel has no CAN): byte-identical trajectories.
# Label vcan only (not sim): it boots a guest (~30 s), the sim label stays quick.
add_test(NAME pytest_sim_vcan
         COMMAND ${WB_PYTHON} -m pytest -q ${WB_ROOT}/tests/sim/test_sim_vcan.py)
set_tests_properties(pytest_sim_vcan PROPERTIES
  ENVIRONMENT "WB_ROOT=${WB_ROOT};WB_HOST_BUILD=${CMAKE_BINARY_DIR}"
  TIMEOUT 900 LABELS vcan)
