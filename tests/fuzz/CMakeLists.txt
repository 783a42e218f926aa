# tests/fuzz — hostile-input harnesses for the OBJ, MTL, PLY and JSON scene
# loaders and the .rays reader (docs/design.md §7). Enabled by -DSGRT_BUILD_FUZZ=ON.
#
# With clang and libFuzzer (compiler-rt, Debian libclang-rt-14-dev) each
# fuzz_<name> is a libFuzzer binary built with AddressSanitizer and
# UndefinedBehaviorSanitizer, and so is the parser code it links: host/scene
# and host/util are compiled a second time into sgrt_fuzz_parsers with
# coverage instrumentation (no OpenCL, no kernels). With any other compiler
# the same harnesses link replay_main.c instead, which runs each input once.
# Either way CTest (label "fuzz") replays the committed corpus.
include(CheckCSourceCompiles)

set(SGRT_FUZZ_ENGINE "replay")
if(CMAKE_C_COMPILER_ID MATCHES "Clang")
  set(CMAKE_REQUIRED_FLAGS "-fsanitize=fuzzer")
  check_c_source_compiles(
    "#include <stdint.h>
     #include <stddef.h>
     int LLVMFuzzerTestOneInput(const uint8_t *d, size_t n) { (void)d; (void)n; return 0; }"
    SGRT_HAVE_LIBFUZZER)
  unset(CMAKE_REQUIRED_FLAGS)
  if(SGRT_HAVE_LIBFUZZER)
    set(SGRT_FUZZ_ENGINE "libfuzzer")
  endif()
endif()
message(STATUS "sgrt: fuzz engine ${SGRT_FUZZ_ENGINE}")

set(SGRT_FUZZ_SAN -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
if(SGRT_FUZZ_ENGINE STREQUAL "libfuzzer")
  set(SGRT_FUZZ_LIB_FLAGS -fsanitize=fuzzer-no-link ${SGRT_FUZZ_SAN})
  set(SGRT_FUZZ_EXE_FLAGS -fsanitize=fuzzer ${SGRT_FUZZ_SAN})
elseif(NOT SGRT_SANITIZE)
  # replay mode: still catch memory errors where the compiler can
  set(SGRT_FUZZ_LIB_FLAGS ${SGRT_FUZZ_SAN})
  set(SGRT_FUZZ_EXE_FLAGS ${SGRT_FUZZ_SAN})
endif()

file(GLOB SGRT_FUZZ_PARSER_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_SOURCE_DIR}/host/scene/*.c ${CMAKE_SOURCE_DIR}/host/util/*.c)
add_library(sgrt_fuzz_parsers STATIC ${SGRT_FUZZ_PARSER_SOURCES})
target_include_directories(sgrt_fuzz_parsers
  PUBLIC ${CMAKE_SOURCE_DIR}/include ${CMAKE_SOURCE_DIR}/host)
target_compile_options(sgrt_fuzz_parsers PRIVATE ${SGRT_WARNINGS} ${SGRT_FUZZ_LIB_FLAGS})
# No compiled-in scene directories: an input must not reach real scenes.
target_compile_definitions(sgrt_fuzz_parsers PRIVATE
  CL_TARGET_OPENCL_VERSION=120 SGRT_SHARED_SCENES="/nonexistent/sgrt-fuzz-scenes")
target_link_libraries(sgrt_fuzz_parsers PUBLIC ZLIB::ZLIB cjson OpenCL::OpenCL Threads::Threads m)

foreach(name obj mtl ply json rays)
  set(target fuzz_${name})
  add_executable(${target} fuzz_${name}.c fuzz_common.c)
  if(NOT SGRT_FUZZ_ENGINE STREQUAL "libfuzzer")
    target_sources(${target} PRIVATE replay_main.c)
  endif()
  target_compile_options(${target} PRIVATE ${SGRT_WARNINGS} ${SGRT_FUZZ_EXE_FLAGS})
  target_link_options(${target} PRIVATE ${SGRT_FUZZ_EXE_FLAGS})
  target_link_libraries(${target} PRIVATE sgrt_fuzz_parsers)
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  if(SGRT_FUZZ_ENGINE STREQUAL "libfuzzer")
    add_test(NAME ${target}_replay COMMAND ${target} -runs=0 ${corpus})
  else()
    add_test(NAME ${target}_replay COMMAND ${target} ${corpus})
  endif()
  set_tests_properties(${target}_replay PROPERTIES LABELS fuzz TIMEOUT 300)
endforeach()
