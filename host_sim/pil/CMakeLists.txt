# Processor-in-the-loop (host side; the boards are firmware/ports/qemu/pil_board.c under QEMU):
#   wb_pil         PilBoards, the bridge from the lockstep to the boards' SLCAN sockets, linked
#                  into wb-sim (--transport pil)
#   wb-pil-board   the PIL board compiled for the host (wb-pil-board-fixed: fixed point), the
#                  twin the PIL-vs-SIL test (tests/pil) compares the QEMU boards with
if(NOT TARGET wb-sim)
  message(FATAL_ERROR "host_sim/pil needs host_sim/trial (list trial before pil)")
endif()
add_library(wb_pil STATIC pil_boards.cpp)
target_include_directories(wb_pil PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(wb_pil PUBLIC wb_host_can wb_slcan)
target_link_libraries(wb-sim wb_pil)

foreach(backend float fixed)
  if(backend STREQUAL "float")
    set(exe wb-pil-board)
  else()
    set(exe wb-pil-board-fixed)
  endif()
  add_executable(${exe} wb_pil_board.c)
  target_link_libraries(${exe} wb_pil_node_${backend})
  set_target_properties(${exe} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endforeach()
