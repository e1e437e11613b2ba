# The fricomp C core as a CMake library, for a firmware or C user who wants the core
# without Python. The Python package does not use this file (build_core.py compiles the
# same sources through cffi); `make cmake-check` at the top builds it, installs it and
# builds and runs tests/c against the installed package (tests/cmake/).
#
#   cmake -S csrc -B build/core -DFRICOMP_USE_FLOAT=ON
#   cmake --build build/core && cmake --install build/core --prefix /opt/fricomp
#
# and in the consumer:  find_package(fricomp CONFIG REQUIRED)
#                       target_link_libraries(app PRIVATE fricomp::fricomp)
#                       #include "fricomp.h"   (or only the headers it uses)
#
# A project that vendors csrc/ (alone or with the repository) can add_subdirectory() it
# and link fricomp::fricomp too.
cmake_minimum_required(VERSION 3.16)

# The version is written once, in the Python package; read it from there. A project that
# vendors csrc/ alone (add_subdirectory) has no Python package: there the version is
# FRICOMP_VERSION if the project sets it, else 0.0.0.
set(_fricomp_init "${CMAKE_CURRENT_LIST_DIR}/../src/fricomp/__init__.py")
if(EXISTS "${_fricomp_init}")
    file(STRINGS "${_fricomp_init}" _fricomp_version_line
         REGEX "^__version__ = \"[0-9]+\\.[0-9]+\\.[0-9]+")
    string(REGEX MATCH "[0-9]+\\.[0-9]+\\.[0-9]+" FRICOMP_VERSION "${_fricomp_version_line}")
    if(NOT FRICOMP_VERSION)
        message(FATAL_ERROR "fricomp: no __version__ found in src/fricomp/__init__.py")
    endif()
elseif(NOT FRICOMP_VERSION)
    set(FRICOMP_VERSION 0.0.0)
    message(STATUS "fricomp: csrc/ without src/fricomp/__init__.py: version ${FRICOMP_VERSION} (set FRICOMP_VERSION)")
endif()

project(fricomp VERSION ${FRICOMP_VERSION} LANGUAGES C
        DESCRIPTION "Friction compensation for motor drives: the C99 core")

option(BUILD_SHARED_LIBS "Build fricomp as a shared library (default: static)" OFF)
option(FRICOMP_USE_FLOAT "Single precision: every fc_real_t is a float (-DFC_USE_FLOAT)" OFF)
# The closed-loop simulator (fc_sim), the step-by-step environment (fc_env), the
# encoder model (fc_sensor) and the plant and friction models (fc_plant, fc_friction):
# a firmware build leaves them out. The controller does not reference them (its oracle
# kind takes the true friction as a feed-forward input from the simulation loop).
option(FRICOMP_SIMULATION "Include the closed-loop simulator, the environment, the sensor, plant and friction models" ON)
option(FRICOMP_WARNINGS_AS_ERRORS "Treat compiler warnings as errors (on in the project's own checks)" OFF)

include(GNUInstallDirs)
set(_src "${CMAKE_CURRENT_LIST_DIR}/fricomp")
# Every source and header of the core is built, as build_core.py and tests/c do: the
# directory is the one list. Only the simulation parts are named here.
file(GLOB _fricomp_sources CONFIGURE_DEPENDS "${_src}/*.c")
file(GLOB _fricomp_headers CONFIGURE_DEPENDS "${_src}/*.h")
list(REMOVE_ITEM _fricomp_headers "${_src}/fc_math.h")  # internal: math.h at fc_real_t precision
set(_fricomp_simulation fc_sim fc_env fc_sensor fc_plant fc_friction)
if(NOT FRICOMP_SIMULATION)
    foreach(_part IN LISTS _fricomp_simulation)
        list(REMOVE_ITEM _fricomp_sources "${_src}/${_part}.c")
        list(REMOVE_ITEM _fricomp_headers "${_src}/${_part}.h")
    endforeach()
    # the umbrella header includes fc_sim.h and fc_env.h: include the headers one by one
    list(REMOVE_ITEM _fricomp_headers "${_src}/fricomp.h")
endif()

add_library(fricomp ${_fricomp_sources})
add_library(fricomp::fricomp ALIAS fricomp)
set_target_properties(fricomp PROPERTIES
    C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
    VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
    POSITION_INDEPENDENT_CODE ON)
target_include_directories(fricomp PUBLIC
    $<BUILD_INTERFACE:${_src}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/fricomp>)
# PUBLIC: fc_real_t is part of every struct and prototype, so a consumer must see the
# same precision as the library (fc_real_size() tells it at run time).
if(FRICOMP_USE_FLOAT)
    target_compile_definitions(fricomp PUBLIC FC_USE_FLOAT)
endif()
# the flags of tests/c/Makefile and rt/Makefile
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(fricomp PRIVATE -Wall -Wextra -pedantic
                           $<$<BOOL:${FRICOMP_WARNINGS_AS_ERRORS}>:-Werror>)
endif()
# <math.h> lives in libm on Unix-like C libraries (glibc, newlib); elsewhere in libc
find_library(FRICOMP_LIBM m)
if(FRICOMP_LIBM)
    target_link_libraries(fricomp PUBLIC m)
endif()

include(CMakePackageConfigHelpers)
set(_cmakedir "${CMAKE_INSTALL_LIBDIR}/cmake/fricomp")
install(TARGETS fricomp EXPORT fricompTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${_fricomp_headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/fricomp)
install(EXPORT fricompTargets NAMESPACE fricomp:: DESTINATION ${_cmakedir})
file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/fricompConfig.cmake.in" [=[
@PACKAGE_INIT@
# How this copy was built, for a consumer that wants to check it
set(FRICOMP_USE_FLOAT @FRICOMP_USE_FLOAT@)
set(FRICOMP_SIMULATION @FRICOMP_SIMULATION@)
include("${CMAKE_CURRENT_LIST_DIR}/fricompTargets.cmake")
check_required_components(fricomp)
]=])
configure_package_config_file("${CMAKE_CURRENT_BINARY_DIR}/fricompConfig.cmake.in"
    "${CMAKE_CURRENT_BINARY_DIR}/fricompConfig.cmake" INSTALL_DESTINATION ${_cmakedir})
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/fricompConfigVersion.cmake"
    COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/fricompConfig.cmake"
              "${CMAKE_CURRENT_BINARY_DIR}/fricompConfigVersion.cmake"
        DESTINATION ${_cmakedir})
