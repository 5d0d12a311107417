# host_sim/common: what the simulation, the planner and the tools share: the protocol codec in
# physical units, the CAN master, and the plant-bus link to the boards (in-process or on a bus).
add_library(wb_host_can STATIC can_codec.cpp can_master.cpp plant_link.cpp)
target_include_directories(wb_host_can PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(wb_host_can PUBLIC wb_proto)
target_include_directories(wb_host_can PUBLIC ${WB_ROOT}/firmware/hal)
target_link_libraries(wb_host_can PUBLIC wb_board_float wb_inproc)
