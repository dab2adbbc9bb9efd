cmake_minimum_required(VERSION 3.20)
project(trc LANGUAGES CXX VERSION 0.1.0)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(TRC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TRC_TESTS "Build the tests" ON)
option(TRC_FUZZ "Build the libFuzzer targets (clang; tools/fuzz.sh)" OFF)

add_compile_options(-Wall -Wextra)
if(TRC_FUZZ)
  # Every library instrumented for coverage and checked; the targets add libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(TRC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(embree 3.13 REQUIRED)
find_package(OpenImageIO REQUIRED)
# Debian's OIIO target lists /usr/include/opencv4, which only libopencv-dev
# provides and trc does not use: drop it rather than install OpenCV.
get_target_property(_oiio_inc OpenImageIO::OpenImageIO INTERFACE_INCLUDE_DIRECTORIES)
list(FILTER _oiio_inc EXCLUDE REGEX "opencv")
set_target_properties(OpenImageIO::OpenImageIO PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_oiio_inc}")
# Debian 12's OCIO CMake config computes a wrong prefix (/include): use pkg-config.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OCIO REQUIRED IMPORTED_TARGET OpenColorIO)
find_package(Imath REQUIRED)
find_package(TBB REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(nlohmann_json REQUIRED)
set(OpenGL_GL_PREFERENCE GLVND)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)

add_subdirectory(renderer)
add_subdirectory(integrators)
add_subdirectory(cache)
add_subdirectory(tools)

if(TRC_TESTS OR TRC_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(TRC_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
