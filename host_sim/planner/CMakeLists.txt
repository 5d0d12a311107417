# Arm posture and stiffness planner (eq. 19 of Mingo Hoffman et al., Humanoids 2013):
#   wb_planner      the library (C++17, Eigen, NLopt)
#   planner-solve   CLI, one problem or --batch JSON lines -> JSON (nlohmann-json, CLI11)
#   planner-bench   in-process timing of the methods over a JSONL file (tools/bench_planner.py)
#   planner-bench3  eq. 19 in 3-D: random problems, default vs reference (tools/bench_planner3.py)
# Tests (ctest): planner_unit, planner_solve, planner_trigger, planner_contact_alpha,
# planner_arm_planner, planner_3d (C++), pytest_planner (CLI, plot, tools).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_path(NLOPT_INCLUDE_DIR nlopt.hpp REQUIRED)
find_library(NLOPT_LIBRARY nlopt REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)

add_library(wb_planner STATIC
  src/alpha.cpp
  src/arm2r.cpp
  src/arm3.cpp
  src/arm_planner.cpp
  src/box_qp.cpp
  src/box_qp3.cpp
  src/contact_alpha.cpp
  src/default_method.cpp
  src/default_method3.cpp
  src/fallback.cpp
  src/feasibility.cpp
  src/grid_search3.cpp
  src/impact.cpp
  src/line_search.cpp
  src/norm.cpp
  src/norm3.cpp
  src/paper_method.cpp
  src/paper_objective.cpp
  src/polish3.cpp
  src/posture3.cpp
  src/posture_cost.cpp
  src/problem3_io.cpp
  src/problem_io.cpp
  src/pso.cpp
  src/random_problem3.cpp
  src/reference_method.cpp
  src/reference_method3.cpp
  src/sagittal_wall.cpp
  src/solver.cpp
  src/solver3.cpp
  src/stiffness.cpp
  src/trigger.cpp
  src/wall_geometry.cpp)
target_include_directories(wb_planner PUBLIC include)
target_include_directories(wb_planner SYSTEM PRIVATE ${NLOPT_INCLUDE_DIR})
target_link_libraries(wb_planner PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
                      PRIVATE ${NLOPT_LIBRARY})

foreach(tool planner-solve planner-bench planner-bench3)
  string(REPLACE "-" "_" src ${tool})
  add_executable(${tool} cli/${src}.cpp)
  # wb_cli (host_sim/trial: the options conventions of every host program) is defined later in
  # the configure run; CMake resolves target names when it generates.
  target_link_libraries(${tool} wb_planner wb_cli)
  set_target_properties(${tool} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endforeach()

# Tests live in tests/planner (owned here, registered here: tests/CMakeLists.txt is the lead's).
set(WB_PLANNER_TESTS ${WB_ROOT}/tests/planner)
foreach(t planner_unit planner_solve planner_trigger planner_contact_alpha
          planner_arm_planner)
  add_executable(test_${t} ${WB_PLANNER_TESTS}/test_${t}.cpp)
  target_include_directories(test_${t} PRIVATE ${WB_ROOT}/tests/support)
  target_link_libraries(test_${t} wb_planner wb_cli)
  add_test(NAME ${t} COMMAND test_${t})
  set_tests_properties(${t} PROPERTIES TIMEOUT 600)
endforeach()
# planner_3d checks the 3-D arm against the URDF tree of wb::sim (urdf_model.hpp).
add_executable(test_planner_3d ${WB_PLANNER_TESTS}/test_planner_3d.cpp)
target_include_directories(test_planner_3d PRIVATE ${WB_ROOT}/tests/support)
target_link_libraries(test_planner_3d wb_planner wb_sim)
target_compile_definitions(test_planner_3d PRIVATE
  WB_SIM_TEST_MODEL="${WB_ROOT}/host_sim/models/coman/coman_2013-11-07_63aa576.urdf")
add_test(NAME planner_3d COMMAND test_planner_3d)
set_tests_properties(planner_3d PROPERTIES TIMEOUT 600)

add_test(NAME pytest_planner
         COMMAND ${WB_PYTHON} -m pytest -q ${WB_PLANNER_TESTS})
set_tests_properties(pytest_planner PROPERTIES
  ENVIRONMENT "PLANNER_BIN=${CMAKE_BINARY_DIR}/bin;WB_ROOT=${WB_ROOT};MPLBACKEND=Agg"
  TIMEOUT 900)
