# wingman_idl: DDS type support generated from wingman.idl by fastddsgen at build time (the
# generated code is not committed). Our warning flags are not applied to generated code.
# Without -typeobject: with it, Fast DDS 2.9.1 crashed (TypeObjectFactory, during endpoint
# discovery) in a participant that discovered our writers; the IDL alone describes the types.
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)
set(gen ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(gen_sources ${gen}/wingman.cxx ${gen}/wingmanPubSubTypes.cxx)
add_custom_command(
  OUTPUT ${gen_sources} ${gen}/wingman.h ${gen}/wingmanPubSubTypes.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}
  COMMAND ${CMAKE_COMMAND} -E remove -f ${gen}/wingmanTypeObject.cxx ${gen}/wingmanTypeObject.h
  COMMAND ${FASTDDSGEN} -replace -d ${gen} ${CMAKE_CURRENT_SOURCE_DIR}/wingman.idl
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/wingman.idl
  COMMENT "fastddsgen wingman.idl"
  VERBATIM)
add_library(wingman_idl STATIC ${gen_sources})
add_library(wingman::idl ALIAS wingman_idl)
target_include_directories(wingman_idl SYSTEM PUBLIC ${gen})
target_link_libraries(wingman_idl PUBLIC fastrtps fastcdr)
set_target_properties(wingman_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)
