cmake_minimum_required(VERSION 3.18)
project(sgrt VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SGRT_WERROR "Treat host warnings as errors" OFF)
set(SGRT_SANITIZE "" CACHE STRING "Sanitizers for host code, e.g. address,undefined")
option(SGRT_WITH_EMBREE "Use Embree 3 as an optional comparison when found" ON)
option(SGRT_MPI "Build the MPI front end of sgrt render (host/mpi/) when MPI is found" ON)
option(SGRT_BUILD_TESTS "Build the cmocka tests" ON)
option(SGRT_BUILD_FUZZ "Build the fuzzing harnesses of tests/fuzz (clang/libFuzzer or AFL++)" OFF)

include(GNUInstallDirs)

find_package(OpenCL REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PNG REQUIRED)
find_package(OpenEXR 3 REQUIRED CONFIG)
find_package(cJSON REQUIRED CONFIG)
find_package(OpenMP REQUIRED COMPONENTS C)
find_package(Threads REQUIRED)
set(SGRT_HAVE_EMBREE 0)
if(SGRT_WITH_EMBREE)
  find_package(embree 3 QUIET CONFIG)
  if(embree_FOUND)
    set(SGRT_HAVE_EMBREE 1)
  endif()
endif()
message(STATUS "sgrt: Embree comparison ${SGRT_HAVE_EMBREE}")
# MPI, like Embree: optional, used when found (SGRT_MPI=OFF: never). Only
# the sgrt command links it (host/mpi/); the library stays MPI-free.
set(SGRT_HAVE_MPI 0)
if(SGRT_MPI AND NOT SGRT_PYTHON)
  find_package(MPI QUIET COMPONENTS C)
  if(MPI_C_FOUND)
    set(SGRT_HAVE_MPI 1)
    find_program(SGRT_MPIEXEC NAMES mpirun mpiexec HINTS ${MPIEXEC_EXECUTABLE})
  endif()
endif()
message(STATUS "sgrt: MPI front end ${SGRT_HAVE_MPI}")

set(SGRT_WARNINGS -Wall -Wextra -Wshadow -Wno-unused-parameter -Wvla)
if(SGRT_WERROR)
  list(APPEND SGRT_WARNINGS -Werror)
endif()
# No fused multiply-add in host code either: the formulas host and kernels
# share (include/sgrt/layout.h: camera rays, SG cell boundaries) must give
# the kernels' floats, and the kernels turn contraction off. (GCC's default
# in ISO C mode already; clang's is "on".)
set(SGRT_FP_FLAGS -ffp-contract=off)
if(SGRT_SANITIZE)
  add_compile_options(-fsanitize=${SGRT_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${SGRT_SANITIZE})
endif()

# ---- kernels: embedded at build time so that an installed sgrt finds them
file(GLOB SGRT_KERNEL_FILES CONFIGURE_DEPENDS
  ${CMAKE_SOURCE_DIR}/kernels/*.cl ${CMAKE_SOURCE_DIR}/kernels/*.h)
list(APPEND SGRT_KERNEL_FILES ${CMAKE_SOURCE_DIR}/include/sgrt/layout.h)
set(SGRT_EMBED_C ${CMAKE_BINARY_DIR}/generated/kernels_embedded.c)
string(REPLACE ";" "|" SGRT_KERNEL_FILES_ARG "${SGRT_KERNEL_FILES}")
add_custom_command(
  OUTPUT ${SGRT_EMBED_C}
  COMMAND ${CMAKE_COMMAND} -DOUT=${SGRT_EMBED_C} -DROOT=${CMAKE_SOURCE_DIR}
          "-DFILES=${SGRT_KERNEL_FILES_ARG}" -P ${CMAKE_SOURCE_DIR}/cmake/embed_kernels.cmake
  DEPENDS ${SGRT_KERNEL_FILES} ${CMAKE_SOURCE_DIR}/cmake/embed_kernels.cmake
  COMMENT "Embedding OpenCL kernels" VERBATIM)

# ---- libsgrt
file(GLOB_RECURSE SGRT_LIB_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_SOURCE_DIR}/host/cl/*.c ${CMAKE_SOURCE_DIR}/host/scene/*.c
  ${CMAKE_SOURCE_DIR}/host/accel/*.c ${CMAKE_SOURCE_DIR}/host/reference/*.c
  ${CMAKE_SOURCE_DIR}/host/render/*.c ${CMAKE_SOURCE_DIR}/host/bench/*.c
  ${CMAKE_SOURCE_DIR}/host/util/*.c)
# sgrt_library(NAME TYPE): libsgrt as a static (the default, for the command
# and the tests) or shared library (SGRT_BUILD_SHARED, the Python package).
function(sgrt_library name type)
  add_library(${name} ${type} ${SGRT_LIB_SOURCES} ${SGRT_EMBED_C})
  target_include_directories(${name}
    PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${CMAKE_SOURCE_DIR}/host)
  target_compile_options(${name} PRIVATE ${SGRT_WARNINGS} ${SGRT_FP_FLAGS})
  target_compile_definitions(${name} PRIVATE
    CL_TARGET_OPENCL_VERSION=120
    SGRT_SHARED_SCENES="${CMAKE_SOURCE_DIR}/../shared/scenes"
    SGRT_SOURCE_SCENES="${CMAKE_SOURCE_DIR}/scenes"
    SGRT_HAVE_EMBREE=${SGRT_HAVE_EMBREE})
  target_link_libraries(${name}
    PUBLIC OpenCL::OpenCL
    PRIVATE ZLIB::ZLIB PNG::PNG OpenEXR::OpenEXRCore cjson OpenMP::OpenMP_C Threads::Threads m)
  if(SGRT_HAVE_EMBREE)
    target_link_libraries(${name} PRIVATE embree)
  endif()
endfunction()
option(SGRT_PYTHON "Build for the Python package (python/): only the shared library, installed into the package" OFF)
if(SGRT_PYTHON)
  # scikit-build-core (python/pyproject.toml): the wheel holds the Python
  # package and libsgrt.so with its kernels embedded; nothing else is built.
  # One file, no version links: the package loads libsgrt.so beside itself.
  sgrt_library(sgrt_shared SHARED)
  set_target_properties(sgrt_shared PROPERTIES OUTPUT_NAME sgrt)
  install(TARGETS sgrt_shared LIBRARY DESTINATION sgrt)
  return()
endif()
sgrt_library(sgrt STATIC)
set_target_properties(sgrt PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
option(SGRT_BUILD_SHARED "Also build libsgrt as a shared library (target sgrt_shared, file libsgrt.so)" OFF)
if(SGRT_BUILD_SHARED)
  sgrt_library(sgrt_shared SHARED)
  set_target_properties(sgrt_shared PROPERTIES OUTPUT_NAME sgrt
    VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
endif()

# ---- the sgrt command: a client of the public API only (include/sgrt/,
# through the sgrt target's public include directory; no host/ headers)
file(GLOB SGRT_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/host/cli/*.c)
if(SGRT_HAVE_MPI)
  file(GLOB SGRT_MPI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/host/mpi/*.c)
  list(APPEND SGRT_CLI_SOURCES ${SGRT_MPI_SOURCES})
endif()
add_executable(sgrt_cli ${SGRT_CLI_SOURCES})
set_target_properties(sgrt_cli PROPERTIES OUTPUT_NAME sgrt)
target_compile_options(sgrt_cli PRIVATE ${SGRT_WARNINGS})
target_compile_definitions(sgrt_cli PRIVATE CL_TARGET_OPENCL_VERSION=120 SGRT_HAVE_MPI=${SGRT_HAVE_MPI})
target_link_libraries(sgrt_cli PRIVATE sgrt m)
if(SGRT_HAVE_MPI)
  target_link_libraries(sgrt_cli PRIVATE MPI::MPI_C)
endif()

# ---- install: library, headers, CMake package config, pkg-config
install(TARGETS sgrt sgrt_cli EXPORT sgrtTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES include/sgrt/sgrt.h include/sgrt/bench.h include/sgrt/layout.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sgrt)
install(EXPORT sgrtTargets NAMESPACE sgrt:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sgrt)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/sgrtConfig.cmake.in ${CMAKE_BINARY_DIR}/sgrtConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sgrt)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/sgrtConfigVersion.cmake COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_BINARY_DIR}/sgrtConfig.cmake ${CMAKE_BINARY_DIR}/sgrtConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sgrt)
set(SGRT_PC_EMBREE "")
if(SGRT_HAVE_EMBREE)
  set(SGRT_PC_EMBREE "-lembree3")
endif()
configure_file(cmake/sgrt.pc.in ${CMAKE_BINARY_DIR}/sgrt.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/sgrt.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# ---- tests: every tests/<kind>/test_*.c is one cmocka executable, labelled <kind>
# Per-test limit in seconds (scripts/valgrind.sh raises it: under valgrind
# the kernel tests run many times slower).
set(SGRT_TEST_TIMEOUT 900 CACHE STRING "CTest timeout of each cmocka test, in seconds")
if(SGRT_BUILD_TESTS)
  enable_testing()
  find_package(cmocka REQUIRED CONFIG)
  # The kernel tests that trace through the shared programs (fixture
  # kernel_programs below).
  set(SGRT_SHARED_PROGRAM_TESTS test_conformance test_exact test_counters test_sg test_lsg test_bvh test_kd)
  foreach(kind unit kernel regression)
    file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/${kind}/test_*.c)
    foreach(src ${tests})
      get_filename_component(name ${src} NAME_WE)
      add_executable(${name} ${src} ${CMAKE_SOURCE_DIR}/tests/support/support.c
        ${CMAKE_SOURCE_DIR}/tests/support/exact_rays.c)
      target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/host ${CMAKE_SOURCE_DIR}/tests/support)
      target_compile_options(${name} PRIVATE ${SGRT_WARNINGS})
      target_compile_definitions(${name} PRIVATE CL_TARGET_OPENCL_VERSION=120
        SGRT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
        SGRT_CLI="$<TARGET_FILE:sgrt_cli>")
      target_link_libraries(${name} PRIVATE sgrt ${CMOCKA_LIBRARIES} cmocka OpenMP::OpenMP_C m)
      add_test(NAME ${name} COMMAND ${name})
      set_tests_properties(${name} PROPERTIES LABELS ${kind} TIMEOUT ${SGRT_TEST_TIMEOUT}
        ENVIRONMENT "SGRT_CACHE_DIR=${CMAKE_BINARY_DIR}/kernel-cache")
      if(name IN_LIST SGRT_SHARED_PROGRAM_TESTS)
        set_tests_properties(${name} PROPERTIES FIXTURES_REQUIRED kernel_programs)
      endif()
    endforeach()
  endforeach()
  # test_conformance in two CTest tests that run at once: its built-in
  # scenes against the oracle (a third of its time in the default tier, half
  # of it in the full tier, where every tree's own-stack programs took
  # 345 s of the executable's 11 minutes alone) and every other case.
  # build/test_conformance by hand runs every case.
  set_tests_properties(test_conformance PROPERTIES ENVIRONMENT
    "SGRT_CACHE_DIR=${CMAKE_BINARY_DIR}/kernel-cache;SGRT_TEST_SKIP=test_builtin_oracle")
  add_test(NAME test_conformance_builtin_oracle COMMAND test_conformance)
  set_tests_properties(test_conformance_builtin_oracle PROPERTIES LABELS kernel TIMEOUT ${SGRT_TEST_TIMEOUT}
    FIXTURES_REQUIRED kernel_programs
    ENVIRONMENT "SGRT_CACHE_DIR=${CMAKE_BINARY_DIR}/kernel-cache;SGRT_TEST_FILTER=test_builtin_oracle")
  # The kernel programs the default tier's kernel tests share (the stack
  # rounded up, tests/support sgrt_test_device_scene), built first by two
  # processes into the kernel caches (tests/kernel/programs.c): the tests
  # that use them find them there instead of each compiling the same ones
  # at once. CTest adds them to any selection of those tests (-R); in the
  # full tier they pass at once.
  add_executable(sgrt_test_programs ${CMAKE_SOURCE_DIR}/tests/kernel/programs.c
    ${CMAKE_SOURCE_DIR}/tests/support/support.c ${CMAKE_SOURCE_DIR}/tests/support/exact_rays.c)
  target_include_directories(sgrt_test_programs PRIVATE ${CMAKE_SOURCE_DIR}/host ${CMAKE_SOURCE_DIR}/tests/support)
  target_compile_options(sgrt_test_programs PRIVATE ${SGRT_WARNINGS})
  target_compile_definitions(sgrt_test_programs PRIVATE CL_TARGET_OPENCL_VERSION=120
    SGRT_SOURCE_DIR="${CMAKE_SOURCE_DIR}" SGRT_CLI="$<TARGET_FILE:sgrt_cli>")
  target_link_libraries(sgrt_test_programs PRIVATE sgrt ${CMOCKA_LIBRARIES} cmocka OpenMP::OpenMP_C m)
  foreach(k 0 1)
    add_test(NAME kernel_programs_${k} COMMAND sgrt_test_programs ${k} 2)
    set_tests_properties(kernel_programs_${k} PROPERTIES LABELS kernel TIMEOUT ${SGRT_TEST_TIMEOUT}
      FIXTURES_SETUP kernel_programs ENVIRONMENT "SGRT_CACHE_DIR=${CMAKE_BINARY_DIR}/kernel-cache")
  endforeach()
  # The exactness measurement (scripts/bench-exactness.sh): every structure
  # and Embree against the host oracle on the ray classes of exact_rays.h.
  add_executable(sgrt_exactness ${CMAKE_SOURCE_DIR}/tests/tools/exactness.c
    ${CMAKE_SOURCE_DIR}/tests/support/exact_rays.c)
  target_include_directories(sgrt_exactness PRIVATE ${CMAKE_SOURCE_DIR}/host ${CMAKE_SOURCE_DIR}/tests/support)
  target_compile_options(sgrt_exactness PRIVATE ${SGRT_WARNINGS})
  target_compile_definitions(sgrt_exactness PRIVATE CL_TARGET_OPENCL_VERSION=120)
  target_link_libraries(sgrt_exactness PRIVATE sgrt OpenMP::OpenMP_C m)
  # The kernels for GPU targets (NVIDIA PTX, AMD GCN) with the clang PoCL
  # depends on: no diagnostic, no undefined helper, no double-precision value
  # (tests/kernel/gpu-compile.sh).
  # Skipped (exit 77) without such a clang; not in sanitizer builds, which
  # would only run the same compiles again.
  find_program(SGRT_CLANG NAMES clang-15 clang)
  if(NOT SGRT_SANITIZE)
    add_test(NAME kernel_gpu_compile
      COMMAND ${CMAKE_SOURCE_DIR}/tests/kernel/gpu-compile.sh ${SGRT_CLANG} ${CMAKE_SOURCE_DIR})
    set_tests_properties(kernel_gpu_compile PROPERTIES LABELS kernel TIMEOUT 600 SKIP_RETURN_CODE 77)
  endif()
  # Every fault point of the representative runs failed in turn,
  # and hostile state on disk (docs/faults.md). Both run the sgrt command
  # (skipped, exit 77, without an OpenCL device, failed under
  # SGRT_REQUIRE_DEVICE=1: tests/support/need-device.sh);
  # in sanitizer builds they run it under ASan/UBSan (a report fails them).
  # fault-injection fails at most SGRT_FAULT_MAX points of each kind per run
  # (evenly spaced; 0: every one): 16 here, 8 under the sanitizers, where a
  # run costs about twice as much; 4 in the default test tier (README
  # "Tests"; SGRT_TEST_TIER=full runs SGRT_FAULT_MAX).
  # (-DSGRT_FAULT_MAX=N overrides.)
  if(NOT DEFINED SGRT_FAULT_MAX)
    if(SGRT_SANITIZE)
      set(SGRT_FAULT_MAX 8)
    else()
      set(SGRT_FAULT_MAX 16)
    endif()
  endif()
  foreach(script fault-injection hostile-disk)
    add_test(NAME ${script}
      COMMAND ${CMAKE_SOURCE_DIR}/tests/regression/${script}.sh $<TARGET_FILE:sgrt_cli>
              ${CMAKE_BINARY_DIR}/test-work/${script})
    set_tests_properties(${script} PROPERTIES LABELS regression TIMEOUT 1200 SKIP_RETURN_CODE 77
      ENVIRONMENT "SGRT_FAULT_MAX=${SGRT_FAULT_MAX};SGRT_FAULT_MAX_DEFAULT_TIER=4")
  endforeach()
  # sgrt render under mpirun (docs/mpi.md): 2 and 3 ranks bit-identical to
  # one process, error log, checkpoints, SIGUSR1, and a fault on one rank
  # (refused option, differing options, unreadable scene, allocation, launch,
  # killed rank): a non-zero exit within the limit and no output.
  if(SGRT_HAVE_MPI AND SGRT_MPIEXEC)
    add_test(NAME mpi
      COMMAND ${CMAKE_SOURCE_DIR}/tests/regression/mpi.sh $<TARGET_FILE:sgrt_cli> ${SGRT_MPIEXEC}
              ${CMAKE_BINARY_DIR}/test-work/mpi)
    set_tests_properties(mpi PROPERTIES LABELS regression TIMEOUT 600 SKIP_RETURN_CODE 77
      ENVIRONMENT "SGRT_CACHE_DIR=${CMAKE_BINARY_DIR}/kernel-cache")
  endif()
  # The Python package (python/): a virtual environment, pip install, pytest
  # (tests/python/pytest.sh; skipped, exit 77, without python3-venv). Not in
  # sanitizer builds: the package builds its own libsgrt.so.
  if(NOT SGRT_SANITIZE)
    add_test(NAME python_pytest
      COMMAND ${CMAKE_SOURCE_DIR}/tests/python/pytest.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR}
              $<TARGET_FILE:sgrt_cli>)
    set_tests_properties(python_pytest PROPERTIES LABELS python TIMEOUT ${SGRT_TEST_TIMEOUT} SKIP_RETURN_CODE 77
      ENVIRONMENT "SGRT_CACHE_DIR=${CMAKE_BINARY_DIR}/kernel-cache")
  endif()
  # The install target: a consumer links libsgrt through the CMake package
  # config and through pkg-config; the installed sgrt finds its kernels.
  # (Not in sanitizer builds: the consumer is built without the runtime.)
  if(NOT SGRT_SANITIZE)
    add_test(NAME install_consumer
      COMMAND ${CMAKE_SOURCE_DIR}/tests/install/check-install.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
    set_tests_properties(install_consumer PROPERTIES LABELS unit TIMEOUT 300)
  endif()
  # The order of a first `ctest -j` (later runs order by the times CTest
  # recorded, Testing/Temporary/CTestCostData.txt): the longest first, so
  # that none of them starts last. COST: wall seconds of each in a fresh
  # clone's default-tier run (scripts/test.sh, 2 cores, load about 2; the
  # two test_conformance parts measured apart; README "Tests").
  foreach(cost IN ITEMS test_ilsg:90 fault-injection:58 python_pytest:35 mpi:28 kernel_programs_0:30
                        kernel_programs_1:30 kernel_gpu_compile:27 test_pathtrace:26
                        test_conformance_builtin_oracle:20 test_sg:19 test_lsg:19 test_kd:13 test_conformance:12
                        test_bvh:12 test_embree:10)
    string(REPLACE ":" ";" cost "${cost}")
    list(GET cost 0 name)
    list(GET cost 1 seconds)
    if(TEST ${name})
      set_tests_properties(${name} PROPERTIES COST ${seconds})
    endif()
  endforeach()
endif()

if(SGRT_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
