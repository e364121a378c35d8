# A firmware-like project outside the btdmp tree: it finds the installed package, generates the
# tables of model.json at build time and links the controller. tests/package/run-package-test.sh
# builds it against a temporary install prefix.
cmake_minimum_required(VERSION 3.25)
project(btdmp_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(btdmp 0.1 REQUIRED)

set(CONSUMER_MODEL ${CMAKE_CURRENT_SOURCE_DIR}/model.json CACHE FILEPATH "model to build in")
add_executable(consumer main.cpp)
target_compile_options(consumer PRIVATE -Wall -Wextra -Werror -fno-exceptions -fno-rtti)
btdmp_add_model(consumer NAME reach MODEL ${CONSUMER_MODEL})
