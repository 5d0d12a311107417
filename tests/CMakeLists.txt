# Every test of the project, run by ctest (`make test`).
#   core_*       unit tests of the control core, host, both backends, under ASan/UBSan
#   backends_*   property test of each backend against the double reference (100,000 cases)
#   sea_plant_*  the core closed around an SEA plant: static stiffness and stability
#   board_*      the board application: state machine, watchdog, every bad-frame class
#   inproc_hil   the HIL script against four boards in-process on the in-process bus
#   host_*       host C++ (GoogleTest): the CAN master and the plant link, in-process boards
#   qemu_*       the same three programs on the target instruction set (Cortex-M3/M4F) under QEMU
#   cppcheck     static analysis of the firmware, no findings allowed
#   fuzz_*       libFuzzer on the board's and the master's frame handlers and the PIL board's
#                SLCAN input, invariants (short run)
#   pil_*        processor-in-the-loop: the SLCAN codec, the PIL bridge (pytest_pil: the trials)
#   pytest_*     Python test suites (firmware image tools, vcan runner, lcm-spy, the trial
#                viewers: pytest_viewers, ...)
#   boot_core    the bootloader core (firmware/boot): protocol, refusals, power cuts, bad frames;
#                qemu_boot_* the same on the target instruction set; pytest_flash over vcan

add_library(wb_check STATIC support/check.c)
target_include_directories(wb_check PUBLIC support)
target_link_libraries(wb_check PUBLIC m)

foreach(backend fixed float)
  add_executable(test_core_${backend} unit/test_core.c)
  target_link_libraries(test_core_${backend} ajc_core_${backend} wb_check)
  add_test(NAME core_${backend} COMMAND test_core_${backend})

  add_executable(test_backends_${backend} unit/test_backends.c ref/ajc_ref.c)
  target_include_directories(test_backends_${backend} PRIVATE ref)
  target_link_libraries(test_backends_${backend} ajc_core_${backend} wb_check)
  add_test(NAME backends_${backend} COMMAND test_backends_${backend})

  add_executable(test_board_${backend} unit/test_board.c)
  target_link_libraries(test_board_${backend} wb_board_${backend} wb_check)
  add_test(NAME board_${backend} COMMAND test_board_${backend})

  add_executable(test_sea_plant_${backend} unit/test_sea_plant.c)
  target_link_libraries(test_sea_plant_${backend} ajc_core_${backend} wb_check)
  add_test(NAME sea_plant_${backend} COMMAND test_sea_plant_${backend})
endforeach()

# On-target tests: the ELFs are built by `make firmware` (firmware/ports/qemu/qemu.mk).
find_program(QEMU_ARM qemu-system-arm REQUIRED)
foreach(combo m3-fixed m4f-float m4f-fixed)
  if(combo MATCHES "^m3")
    set(machine mps2-an385)
  else()
    set(machine mps2-an386)
  endif()
  foreach(prog test_core test_backends test_sea_plant)
    string(REPLACE "test_" "" short ${prog})
    add_test(NAME qemu_${short}_${combo}
             COMMAND ${QEMU_ARM} -M ${machine} -nographic
                     -semihosting-config enable=on,target=native
                     -kernel ${WB_FW_BUILD}/qemu/${combo}/${prog}.elf)
    set_tests_properties(qemu_${short}_${combo} PROPERTIES TIMEOUT 300)
  endforeach()
endforeach()

# The wall-clock stall backstop of the board process (firmware/ports/linux/wb_stall.c): its
# timing as a pure function, on the host; tests/vcan checks it in a real board process.
add_executable(test_stall unit/test_stall.c)
target_link_libraries(test_stall wb_stall wb_check)
add_test(NAME board_stall_timer COMMAND test_stall)

# Static analysis of the firmware sources (core and board code), both backends.
find_program(CPPCHECK cppcheck REQUIRED)
add_test(NAME cppcheck
         COMMAND ${CMAKE_COMMAND} -E env WB_ROOT=${WB_ROOT} CPPCHECK=${CPPCHECK}
                 WB_GEN_DIR=${CMAKE_BINARY_DIR}/gen
                 bash ${WB_ROOT}/tests/static/run_cppcheck.sh)

# The scripted master + plant stand-in of the HIL tests, on SocketCAN (tests/vcan) and with four
# boards in-process on the in-process bus (inproc_hil; same script, same frames).
add_library(hil_script STATIC hil/hil_script.c)
target_include_directories(hil_script PUBLIC hil)
target_link_libraries(hil_script PUBLIC wb_proto m)
target_include_directories(hil_script PUBLIC ${WB_ROOT}/firmware/hal)
add_executable(hil_master vcan/hil_master.c)
target_link_libraries(hil_master hil_script wb_socketcan)
set_target_properties(hil_master PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# The plant-stall backstop of one board process (tests/vcan, in the same guest run).
add_executable(stall_master vcan/stall_master.c)
target_link_libraries(stall_master hil_script wb_board_float wb_socketcan)
set_target_properties(stall_master PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
add_executable(test_inproc_hil unit/test_inproc_hil.c)
target_link_libraries(test_inproc_hil hil_script wb_board_float wb_inproc)
set_target_properties(test_inproc_hil PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
add_test(NAME inproc_hil COMMAND test_inproc_hil)

# The C side of the DBC consistency test (tests/protocol/test_dbc_consistency.py).
add_executable(proto_vectors protocol/proto_vectors.c)
target_link_libraries(proto_vectors wb_proto)

# libFuzzer harness on the board's frame handler: a short run from the saved corpus here;
# `make fuzz` runs 10 million executions per backend.
find_program(CLANG clang REQUIRED)
add_test(NAME fuzz_board_short
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz.sh ${CMAKE_BINARY_DIR}/fuzz
                 ${CMAKE_BINARY_DIR}/gen 20000)
set_tests_properties(fuzz_board_short PROPERTIES TIMEOUT 600)
# The same for the CAN master's frame handler (host_sim/common CanMaster::poll): every frame
# accounted for once, nothing accepted that does not decode, per-node counts consistent.
find_program(CLANGXX clang++ REQUIRED)
add_test(NAME fuzz_master_short
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_master.sh ${CMAKE_BINARY_DIR}/fuzz
                 ${CMAKE_BINARY_DIR}/gen 20000)
set_tests_properties(fuzz_master_short PROPERTIES TIMEOUT 600)

# Host C++ tests (GoogleTest).
find_package(GTest REQUIRED)
add_executable(test_can_master host/test_can_master.cpp)
target_link_libraries(test_can_master wb_host_can wb_board_float wb_inproc GTest::gtest_main)
add_test(NAME host_can_master COMMAND test_can_master)
add_executable(test_plant_link host/test_plant_link.cpp)
target_link_libraries(test_plant_link wb_host_can GTest::gtest_main)
add_test(NAME host_plant_link COMMAND test_plant_link)

# Python suites, with the project venv. The trial physics (tests/trial/test_physics.py) is its
# own ctest entry so that it runs beside the other trial tests under ctest -j.
foreach(suite protocol fwtools vcan trial)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${suite})
    add_test(NAME pytest_${suite}
             COMMAND ${WB_PYTHON} -m pytest -q ${CMAKE_CURRENT_SOURCE_DIR}/${suite}
                     --ignore=${CMAKE_CURRENT_SOURCE_DIR}/trial/test_physics.py
                     --ignore=${CMAKE_CURRENT_SOURCE_DIR}/trial/test_faults.py
                     --ignore=${CMAKE_CURRENT_SOURCE_DIR}/trial/test_sweep.py
                     --ignore=${CMAKE_CURRENT_SOURCE_DIR}/trial/test_polar_sweep.py
                     --ignore=${CMAKE_CURRENT_SOURCE_DIR}/trial/test_omni.py
                     --ignore=${CMAKE_CURRENT_SOURCE_DIR}/trial/test_leaning.py
                     --ignore=${CMAKE_CURRENT_SOURCE_DIR}/trial/test_export_mcap.py
                     --ignore=${CMAKE_CURRENT_SOURCE_DIR}/trial/test_rerun.py
                     --ignore=${CMAKE_CURRENT_SOURCE_DIR}/trial/test_browser.py)
    set_tests_properties(pytest_${suite} PROPERTIES
      ENVIRONMENT "WALLBRACE_FW_BUILD=${WB_FW_BUILD};WB_ROOT=${WB_ROOT};WB_HOST_BUILD=${CMAKE_BINARY_DIR}"
      TIMEOUT 1500)
  endif()
endforeach()
# lcm-spy on a replayed log under Xvfb (tests/spy): needs the jar of the Java LCM types, which
# the lcmtypes build makes when a JDK is found (tools/setup.sh installs one); the test says so
# when it is missing rather than passing without it.
add_test(NAME pytest_spy COMMAND ${WB_PYTHON} -m pytest -q ${CMAKE_CURRENT_SOURCE_DIR}/spy)
set_tests_properties(pytest_spy PROPERTIES
  ENVIRONMENT "WB_ROOT=${WB_ROOT};WB_HOST_BUILD=${CMAKE_BINARY_DIR};WB_LCMTYPES_PYTHON=${CMAKE_BINARY_DIR}/lcmtypes/python"
  TIMEOUT 120)
# The push-survival sweep's tests: their own entry, beside the other trial tests under ctest -j.
add_test(NAME pytest_sweep
         COMMAND ${WB_PYTHON} -m pytest -q ${CMAKE_CURRENT_SOURCE_DIR}/trial/test_sweep.py)
set_tests_properties(pytest_sweep PROPERTIES
  ENVIRONMENT "WB_ROOT=${WB_ROOT};WB_HOST_BUILD=${CMAKE_BINARY_DIR}" TIMEOUT 900)
# Walls at any angle, pushes from any direction (issue 21): the polar sweep's tests.
add_test(NAME pytest_omni
         COMMAND ${WB_PYTHON} -m pytest -q ${CMAKE_CURRENT_SOURCE_DIR}/trial/test_polar_sweep.py
                 ${CMAKE_CURRENT_SOURCE_DIR}/trial/test_omni.py)
set_tests_properties(pytest_omni PROPERTIES
  ENVIRONMENT "WB_ROOT=${WB_ROOT};WB_HOST_BUILD=${CMAKE_BINARY_DIR}" TIMEOUT 1500)
# The fault-injection trials (three of them in the QEMU guest): their own entry, beside the
# other trial tests under ctest -j.
add_test(NAME pytest_faults
         COMMAND ${WB_PYTHON} -m pytest -q ${CMAKE_CURRENT_SOURCE_DIR}/trial/test_faults.py)
set_tests_properties(pytest_faults PROPERTIES
  ENVIRONMENT "WALLBRACE_FW_BUILD=${WB_FW_BUILD};WB_ROOT=${WB_ROOT};WB_HOST_BUILD=${CMAKE_BINARY_DIR}"
  TIMEOUT 2400)  # measured 800-1010 s on 2 shared cores
# The paper's second half: leaning on the wall under further pushes, alpha, contact that ends.
add_test(NAME pytest_leaning
         COMMAND ${WB_PYTHON} -m pytest -q ${CMAKE_CURRENT_SOURCE_DIR}/trial/test_leaning.py)
set_tests_properties(pytest_leaning PROPERTIES
  ENVIRONMENT "WB_ROOT=${WB_ROOT};WB_HOST_BUILD=${CMAKE_BINARY_DIR}" TIMEOUT 1500)
# The trial viewers (tools/trial/export_mcap.py, export_rerun.py, view.py): trial.mcap against
# the LCM log (and a vcan trial's against its candump log), trial.rrd, its live stream, and
# Rerun's web viewer in headless Chromium. One entry, so that the paper trial they share
# (conftest.py viewer_trial) runs once.
add_test(NAME pytest_viewers
         COMMAND ${WB_PYTHON} -m pytest -q -s ${CMAKE_CURRENT_SOURCE_DIR}/trial/test_export_mcap.py
                 ${CMAKE_CURRENT_SOURCE_DIR}/trial/test_rerun.py
                 ${CMAKE_CURRENT_SOURCE_DIR}/trial/test_browser.py)
set_tests_properties(pytest_viewers PROPERTIES
  ENVIRONMENT "WALLBRACE_FW_BUILD=${WB_FW_BUILD};WB_ROOT=${WB_ROOT};WB_HOST_BUILD=${CMAKE_BINARY_DIR}"
  TIMEOUT 2400)  # measured 12 min at a load of 10 on 2 cores
add_test(NAME pytest_physics
         COMMAND ${WB_PYTHON} -m pytest -q ${CMAKE_CURRENT_SOURCE_DIR}/trial/test_physics.py)
set_tests_properties(pytest_physics PROPERTIES
  ENVIRONMENT "WB_ROOT=${WB_ROOT};WB_HOST_BUILD=${CMAKE_BINARY_DIR}" TIMEOUT 900)

# Benchmark workload (run by `make bench` through tools/bench_core.py, not by ctest).
foreach(backend fixed float)
  add_executable(bench_step_host_${backend} bench/bench_step_host.c bench/step_scenario.c)
  target_include_directories(bench_step_host_${backend} PRIVATE bench)
  target_link_libraries(bench_step_host_${backend} ajc_core_${backend})
endforeach()

# Processor-in-the-loop (firmware/ports/qemu, host_sim/pil; README.md "Processor-in-the-loop"):
#   pil_slcan        the SLCAN codec and the PIL board's dispatch: every malformed-line class
#   fuzz_slcan_short libFuzzer on the PIL board's SLCAN input (the port's parser and dispatch)
#   pil_bridge       the bridge against a board that talks garbage, and a silent board
#   pytest_pil       the QEMU boards: malformed SLCAN counted on the target, the short PIL
#                    trials equal to their host twins and to the in-process boards, a board
#                    dying mid-trial named
add_executable(test_slcan pil/test_slcan.c)
target_link_libraries(test_slcan wb_pil_node_float wb_check)
add_test(NAME pil_slcan COMMAND test_slcan)
add_test(NAME fuzz_slcan_short
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_slcan.sh ${CMAKE_BINARY_DIR}/fuzz
                 ${CMAKE_BINARY_DIR}/gen 20000)
set_tests_properties(fuzz_slcan_short PROPERTIES TIMEOUT 600)
add_test(NAME pytest_pil COMMAND ${WB_PYTHON} -m pytest -q -s ${CMAKE_CURRENT_SOURCE_DIR}/pil)
set_tests_properties(pytest_pil PROPERTIES
  ENVIRONMENT "WB_ROOT=${WB_ROOT};WB_HOST_BUILD=${CMAKE_BINARY_DIR};WB_FW_BUILD=${WB_FW_BUILD}"
  TIMEOUT 300 LABELS pil)
add_executable(test_pil_bridge pil/test_pil_bridge.cpp)
target_link_libraries(test_pil_bridge wb_pil wb_pil_node_float GTest::gtest_main)
add_test(NAME pil_bridge COMMAND test_pil_bridge)
set_tests_properties(pil_bridge PROPERTIES TIMEOUT 60)

# The bootloader core on the host (firmware/boot): protocol, refusals, power cuts, malformed frames.
add_executable(test_boot unit/test_boot.c)
target_link_libraries(test_boot wb_boot wb_check)
add_test(NAME boot_core COMMAND test_boot)

# Flashing over CAN on vcan (tests/flash): four Linux bootloader processes and tools/flash in
# the vcan guest; needs the firmware images (make firmware) and wb-bootloader.
add_test(NAME pytest_flash COMMAND ${WB_PYTHON} -m pytest -q ${CMAKE_CURRENT_SOURCE_DIR}/flash)
set_tests_properties(pytest_flash PROPERTIES
  ENVIRONMENT "WALLBRACE_FW_BUILD=${WB_FW_BUILD};WB_ROOT=${WB_ROOT};WB_HOST_BUILD=${CMAKE_BINARY_DIR}"
  TIMEOUT 900)
# The same bootloader core test on the target instruction set (firmware/boot/boot_qemu.mk).
foreach(cpu m3 m4f)
  if(cpu STREQUAL "m3")
    set(machine mps2-an385)
  else()
    set(machine mps2-an386)
  endif()
  add_test(NAME qemu_boot_${cpu}
           COMMAND ${QEMU_ARM} -M ${machine} -nographic -semihosting-config enable=on,target=native
                   -kernel ${WB_FW_BUILD}/qemu/boot/test_boot-${cpu}.elf)
  set_tests_properties(qemu_boot_${cpu} PROPERTIES TIMEOUT 300)
endforeach()
