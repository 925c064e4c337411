# wingman_security: DDS-Security files for a formation: the CA and identities (OpenSSL), the
# governance and the permissions written from the topology. No Fast DDS: it is tested and linked
# without DDS; transport/ hands its properties to the participant.
find_package(OpenSSL 3 REQUIRED)
add_library(wingman_security STATIC src/security.cpp)
add_library(wingman::security ALIAS wingman_security)
target_include_directories(wingman_security PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(wingman_security PUBLIC wingman::scenario
                                       PRIVATE wingman::topics wingman::util OpenSSL::Crypto)
wingman_warnings(wingman_security)
