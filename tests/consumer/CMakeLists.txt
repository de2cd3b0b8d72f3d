# A stand-alone project that uses an installed radiopt exactly as a user
# would: it knows only find_package(radiopt) and radiopt::radiopt, nothing of
# radiopt's own dependencies (Eigen, Embree, tinygltf, ...), which the
# package must bring along. setup.sh `test` builds and runs it:
#
#   cmake -S tests/consumer -B /tmp/c -G Ninja -DCMAKE_PREFIX_PATH=<prefix>
#   cmake --build /tmp/c && /tmp/c/radiopt_consumer testdata/analytic/parallel_squares.gltf
cmake_minimum_required(VERSION 3.22)
project(radiopt_consumer LANGUAGES CXX)

find_package(radiopt 0.1 REQUIRED)

add_executable(radiopt_consumer main.cc)
target_link_libraries(radiopt_consumer PRIVATE radiopt::radiopt)
