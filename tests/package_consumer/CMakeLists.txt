# An application embedding grains through its installed CMake package, as a user's code
# would: nothing from the grains source tree, only find_package. tests/PackageInstallTest.cpp
# installs grains into a temporary prefix and builds this against it:
#   cmake -S tests/package_consumer -B build -DCMAKE_PREFIX_PATH=<prefix>
cmake_minimum_required(VERSION 3.25)
project(grains_consumer LANGUAGES CXX)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)  # the test checks where the headers came from

find_package(grains 0.1 REQUIRED)

add_executable(grains_consumer main.cpp)
target_link_libraries(grains_consumer PRIVATE grains::grains)
