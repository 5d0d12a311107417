# Host builds of the firmware libraries (the same sources are cross-compiled for the MCU by
# firmware/Makefile): the control core per backend, the protocol codec generated from the DBC,
# and the board application per backend.
add_subdirectory(core)

# Protocol tables generated from the one DBC (tools/gen_can_codec.py).
set(WB_GEN_DIR ${CMAKE_BINARY_DIR}/gen)
set(WB_DBC ${CMAKE_CURRENT_SOURCE_DIR}/protocol/wallbrace.dbc)
add_custom_command(
  OUTPUT ${WB_GEN_DIR}/wb_can_gen.h ${WB_GEN_DIR}/wb_can_gen.c ${WB_GEN_DIR}/wb_can_frames.md
  COMMAND ${WB_PYTHON} ${WB_ROOT}/tools/gen_can_codec.py ${WB_DBC} -o ${WB_GEN_DIR}
  DEPENDS ${WB_DBC} ${WB_ROOT}/tools/gen_can_codec.py
  COMMENT "Generating CAN codec tables from wallbrace.dbc")
add_library(wb_proto STATIC protocol/wb_codec.c ${WB_GEN_DIR}/wb_can_gen.c)
target_include_directories(wb_proto PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/protocol ${WB_GEN_DIR})
set_target_properties(wb_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)

foreach(backend fixed float)
  add_library(wb_board_${backend} STATIC app/wb_board.c app/wb_board_io.c)
  target_link_libraries(wb_board_${backend} PUBLIC ajc_core_${backend} wb_proto)
  target_include_directories(wb_board_${backend} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/app
                             ${CMAKE_CURRENT_SOURCE_DIR}/hal)
  target_compile_options(wb_board_${backend} PRIVATE -Wdouble-promotion -Wmissing-prototypes)
endforeach()

# Transports: the in-process bus (any host) and SocketCAN (Linux).
add_library(wb_inproc STATIC ports/inproc/wb_inproc_bus.c)
target_include_directories(wb_inproc PUBLIC ports/inproc hal)
target_link_libraries(wb_inproc PUBLIC wb_proto)
add_library(wb_socketcan STATIC ports/linux/wb_socketcan.c)
target_include_directories(wb_socketcan PUBLIC ports/linux hal)
target_link_libraries(wb_socketcan PUBLIC wb_proto)
# The board process's wall-clock stall backstop: pure, so the host unit tests link it too.
add_library(wb_stall STATIC ports/linux/wb_stall.c)
target_include_directories(wb_stall PUBLIC ports/linux)
# The Linux processes' shared command-line integer check and monotonic clock.
add_library(wb_linux_cli STATIC ports/linux/wb_linux_cli.c)
target_include_directories(wb_linux_cli PUBLIC ports/linux)

# The HIL board process, one binary per numeric backend.
foreach(backend float fixed)
  if(backend STREQUAL "float")
    set(exe armjoint-board)
  else()
    set(exe armjoint-board-fixed)
  endif()
  add_executable(${exe} ports/linux/armjoint_board.c)
  target_link_libraries(${exe} wb_board_${backend} wb_socketcan wb_stall wb_linux_cli)
  set_target_properties(${exe} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endforeach()

# Processor-in-the-loop (ports/qemu, host_sim/pil): the SLCAN line codec, shared by the QEMU
# board and the host bridge, and the PIL board's dispatch per backend, which the host twin
# wb-pil-board runs.
add_library(wb_slcan STATIC ports/qemu/wb_slcan.c)
target_include_directories(wb_slcan PUBLIC ports/qemu)
target_link_libraries(wb_slcan PUBLIC wb_proto)
foreach(backend fixed float)
  add_library(wb_pil_node_${backend} STATIC ports/qemu/pil_node.c)
  target_link_libraries(wb_pil_node_${backend} PUBLIC wb_board_${backend} wb_slcan)
  target_compile_options(wb_pil_node_${backend} PRIVATE -Wdouble-promotion -Wmissing-prototypes)
endforeach()

# The bootloader core (firmware/boot), hardware-free: the flash protocol and the boot decision,
# with the in-memory NOR flash the Linux bootloader process and the tests run it on.
add_library(wb_boot STATIC boot/wb_boot.c boot/wb_boot_boards.c boot/wb_boot_memflash.c
            boards/common/fw_crc32.c)
target_include_directories(wb_boot PUBLIC boot boards boards/common)
target_link_libraries(wb_boot PUBLIC wb_proto)
target_compile_options(wb_boot PRIVATE -Wdouble-promotion -Wmissing-prototypes)
# The Linux bootloader process: file-backed flash on SocketCAN (tests/flash, make flash).
add_executable(wb-bootloader ports/linux/wb_bootloader.c)
target_link_libraries(wb-bootloader wb_boot wb_socketcan wb_linux_cli)
set_target_properties(wb-bootloader PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
