# Each installed public header compiles on its own (a translation unit that includes only
# it), with only what find_package(kinedex) gives, and no private detail/ header is
# installed. Built against the installed package (examples/consumer_test.sh headers).
cmake_minimum_required(VERSION 3.21)
project(kinedex_headers_example LANGUAGES CXX)

find_package(kinedex 0.1 REQUIRED)
get_target_property(include_dir kinedex::core_runtime INTERFACE_INCLUDE_DIRECTORIES)
file(GLOB_RECURSE headers RELATIVE "${include_dir}" "${include_dir}/kinedex/*.hpp")
list(LENGTH headers count)
if(count LESS 50)
  message(FATAL_ERROR "only ${count} headers under ${include_dir}/kinedex: not the installed package")
endif()
set(sources "")
foreach(header IN LISTS headers)
  if(header MATCHES "/detail/")
    message(FATAL_ERROR "a private header is installed: ${header}")
  endif()
  string(MAKE_C_IDENTIFIER "${header}" name)
  set(source "${CMAKE_CURRENT_BINARY_DIR}/tu/${name}.cpp")
  file(WRITE "${source}.new" "#include <${header}>\n")
  file(COPY_FILE "${source}.new" "${source}" ONLY_IF_DIFFERENT)
  list(APPEND sources "${source}")
endforeach()
message(STATUS "${count} public headers, each compiled on its own")
# What is tested is that each unit compiles, not its code: each is parsed and checked only
# (-fsyntax-only), its object file an empty stand-in.
set(CMAKE_CXX_COMPILE_OBJECT
    "<CMAKE_CXX_COMPILER> <DEFINES> <INCLUDES> <FLAGS> -fsyntax-only -c <SOURCE> && \"${CMAKE_COMMAND}\" -E touch <OBJECT>")
add_library(each_header OBJECT ${sources})
target_link_libraries(each_header PRIVATE kinedex::drivers kinedex::sim)
