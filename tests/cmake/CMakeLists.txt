# A consumer of the installed fricomp C core, the way a C or firmware project uses it:
# find_package(fricomp) from an install prefix, link fricomp::fricomp, no path into
# csrc/. Built and run by `make cmake-check` (top-level Makefile) for two installs:
#   - the default (static, double, with the simulator): the C tests of tests/c, built
#     against the library instead of the sources;
#   - a firmware-like one (shared, float, no simulator, plant or friction model): controller_only.c,
#     whose link fails if the controller still references their code.
cmake_minimum_required(VERSION 3.16)
project(fricomp_consumer LANGUAGES C)

find_package(fricomp CONFIG REQUIRED)
message(STATUS "fricomp ${fricomp_VERSION}: float=${FRICOMP_USE_FLOAT} simulation=${FRICOMP_SIMULATION}")

enable_testing()
set(CMAKE_C_STANDARD 99)
set(CMAKE_C_EXTENSIONS OFF)
add_compile_options(-Wall -Wextra -pedantic -Werror)
# the consumer's own define, to check that FC_USE_FLOAT reached it through the target
if(FRICOMP_USE_FLOAT)
    add_compile_definitions(CONSUMER_EXPECTS_FLOAT)
endif()

add_executable(controller_only controller_only.c)
target_link_libraries(controller_only PRIVATE fricomp::fricomp)
add_test(NAME controller_only COMMAND controller_only)

if(FRICOMP_SIMULATION)
    file(GLOB _tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_LIST_DIR}/../c/test_*.c")
    foreach(_path IN LISTS _tests)
        get_filename_component(_name "${_path}" NAME_WE)
        add_executable(${_name} "${_path}")
        target_include_directories(${_name} PRIVATE "${CMAKE_CURRENT_LIST_DIR}/../c")
        target_link_libraries(${_name} PRIVATE fricomp::fricomp)
        # test_commission takes seconds and already runs three times in `make ctest`:
        # here it is built and linked only (the point is the package, not the algorithm)
        if(NOT _name STREQUAL "test_commission")
            add_test(NAME ${_name} COMMAND ${_name})
        endif()
    endforeach()
endif()

# a build without the simulator installs none of its headers
get_target_property(_inc fricomp::fricomp INTERFACE_INCLUDE_DIRECTORIES)
foreach(_sim_header fc_sim.h fc_env.h fc_sensor.h fc_plant.h fc_friction.h)
    if(NOT FRICOMP_SIMULATION AND EXISTS "${_inc}/${_sim_header}")
        message(FATAL_ERROR "FRICOMP_SIMULATION=OFF but ${_inc}/${_sim_header} is installed")
    endif()
endforeach()
if(NOT EXISTS "${_inc}/fc_controller.h")
    message(FATAL_ERROR "fc_controller.h is not installed in ${_inc}")
endif()
