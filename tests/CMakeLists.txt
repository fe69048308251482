add_subdirectory(unit)
add_subdirectory(bench)
include(fuzz/register.cmake)
