# The control core as two host libraries, one per numeric backend (firmware/core/ajc_real.h).
# The same sources are cross-compiled for the MCU by firmware/Makefile.
foreach(backend fixed float)
  string(TOUPPER ${backend} BACKEND)
  add_library(ajc_core_${backend} STATIC ajc_joint.c ajc_stiffness.c)
  target_include_directories(ajc_core_${backend} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(ajc_core_${backend} PUBLIC AJC_BACKEND_${BACKEND})
  target_compile_options(ajc_core_${backend} PRIVATE -Wdouble-promotion -Wmissing-prototypes
                         -Wstrict-prototypes -Wundef -Wvla)
endforeach()
