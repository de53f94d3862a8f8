# kinedex_library(TARGET EXPORT_NAME SOURCES...): one of the project's libraries, built as
# TARGET, exported and aliased as kinedex::EXPORT_NAME, with C++20 and the include
# directory where its headers are <kinedex/FOLDER/...>, in the build and when installed.
set(KINEDEX_BUILD_INCLUDE_DIR ${PROJECT_BINARY_DIR}/include)
file(MAKE_DIRECTORY ${KINEDEX_BUILD_INCLUDE_DIR})
file(CREATE_LINK ${PROJECT_SOURCE_DIR} ${KINEDEX_BUILD_INCLUDE_DIR}/kinedex SYMBOLIC)

function(kinedex_library target export_name)
  if(ARGN)
    add_library(${target} ${ARGN})
    set(scope PUBLIC)
  else()
    add_library(${target} INTERFACE)
    set(scope INTERFACE)
  endif()
  add_library(kinedex::${export_name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${export_name})
  target_compile_features(${target} ${scope} cxx_std_20)
  target_include_directories(${target} ${scope} $<BUILD_INTERFACE:${KINEDEX_BUILD_INCLUDE_DIR}>
                                                $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  install(TARGETS ${target} EXPORT kinedexTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
endfunction()

# kinedex_headers(FOLDER): installs FOLDER's public headers as <kinedex/FOLDER/...>; a
# detail/ folder is private to its room (no public header includes one) and stays out.
function(kinedex_headers folder)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${folder}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/kinedex/${folder}
          FILES_MATCHING PATTERN "*.hpp" PATTERN "detail" EXCLUDE)
endfunction()
