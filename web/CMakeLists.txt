# wingman_web: the live dashboard and the Foxglove WebSocket protocol, served over HTTP and
# WebSocket (Boost.Beast, header-only in libboost-dev) from inside the monitor, and the topology
# editor (wingman topology edit). Knows the formation description (scenario, topology) and
# nothing of DDS.
#
# Front-end libraries come from npm at build time, pinned by web/package-lock.json, and are
# embedded into the library with the page itself (assembler .incbin), so the monitor is one
# self-contained binary: it serves the page with no internet, from any folder and inside a
# container. The libraries' few files land in one flat folder (web/vendor.cmake):
#
# - by default `npm ci` runs into the build folder and the files are copied to
#   ${CMAKE_CURRENT_BINARY_DIR}/vendor (build/web/vendor);
# - with -DWINGMAN_WEB_VENDOR_DIR=<folder> (such a folder from another build) neither npm nor node
#   is needed: the container image's build stage is given the host's build/web/vendor. A missing,
#   empty or stale file (its package-lock.json is not web/package-lock.json) fails the configure
#   step, naming it.
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
include(${CMAKE_CURRENT_SOURCE_DIR}/vendor.cmake)
set(WINGMAN_WEB_VENDOR_DIR "" CACHE PATH
    "folder with the dashboard's front-end files (web/vendor.cmake); empty: npm ci")
set(lock ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json)
if(WINGMAN_WEB_VENDOR_DIR)
  get_filename_component(vendor "${WINGMAN_WEB_VENDOR_DIR}" ABSOLUTE)
  wingman_web_vendor_check(${vendor} ${lock})
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${lock} ${vendor}/package-lock.json)
  set(vendor_stamp "")
  message(STATUS "wingman_web: front-end files from ${vendor} (no npm)")
else()
  find_program(NPM_EXECUTABLE npm)
  if(NOT NPM_EXECUTABLE)
    message(FATAL_ERROR "npm not found: the dashboard's libraries come from npm at build time "
                        "(scripts/install-deps.sh checks for node >= 18 and npm, or installs "
                        "Debian's), or pass -DWINGMAN_WEB_VENDOR_DIR=<build>/web/vendor of a "
                        "build that ran npm")
  endif()
  set(npm_dir ${CMAKE_CURRENT_BINARY_DIR}/npm)
  set(vendor ${CMAKE_CURRENT_BINARY_DIR}/vendor)
  set(vendor_stamp ${CMAKE_CURRENT_BINARY_DIR}/vendor.stamp)
  set(vendor_outputs "")
  foreach(entry IN LISTS WINGMAN_WEB_VENDOR_FILES)
    string(REPLACE "|" ";" parts "${entry}")
    list(GET parts 0 name)
    list(APPEND vendor_outputs ${vendor}/${name})
  endforeach()
  add_custom_command(
    OUTPUT ${vendor_stamp}
    BYPRODUCTS ${vendor_outputs} ${vendor}/package-lock.json
    COMMAND ${CMAKE_COMMAND} -E make_directory ${npm_dir}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/package.json ${lock} ${npm_dir}
    COMMAND ${NPM_EXECUTABLE} ci --no-audit --no-fund --loglevel=error
    COMMAND ${CMAKE_COMMAND} -DNODE_MODULES=${npm_dir}/node_modules -DLOCK=${lock}
            -DVENDOR=${vendor} -P ${CMAKE_CURRENT_SOURCE_DIR}/vendor.cmake
    COMMAND ${CMAKE_COMMAND} -E touch ${vendor_stamp}
    WORKING_DIRECTORY ${npm_dir}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/package.json ${lock} ${CMAKE_CURRENT_SOURCE_DIR}/vendor.cmake
    COMMENT "npm ci: the dashboard's front-end libraries (web/package-lock.json) -> ${vendor}"
    VERBATIM)
  # npm ci runs in ${npm_dir}: WORKING_DIRECTORY must exist at configure time.
  file(MAKE_DIRECTORY ${npm_dir})
endif()
# Where the files are, for the container test (podman build --build-context web-vendor=...).
set(WINGMAN_WEB_VENDOR ${vendor} CACHE INTERNAL "the dashboard's front-end files")

# URL path | kind (html, js, css) | file. The page first, then the vendored libraries.
set(page ${CMAKE_CURRENT_SOURCE_DIR}/page)
set(assets
  "/|html|${page}/index.html"
  "/app.js|js|${page}/app.js"
  "/format.js|js|${page}/format.js"
  "/style.css|css|${page}/style.css"
  "/editor/|html|${page}/editor.html"
  "/editor/editor.js|js|${page}/editor.js"
  "/editor/editor.css|css|${page}/editor.css"
  "/vendor/uPlot.iife.min.js|js|${vendor}/uPlot.iife.min.js"
  "/vendor/uPlot.min.css|css|${vendor}/uPlot.min.css"
  "/vendor/viz-global.js|js|${vendor}/viz-global.js")
set(asm "")
set(decl "")
set(table "")
set(files "")
set(n 0)
foreach(a IN LISTS assets)
  string(REPLACE "|" ";" parts "${a}")
  list(GET parts 0 url)
  list(GET parts 1 kind)
  set(type_html "text/html; charset=utf-8")
  set(type_js "text/javascript; charset=utf-8")
  set(type_css "text/css; charset=utf-8")
  set(type "${type_${kind}}")
  list(GET parts 2 file)
  list(APPEND files ${file})
  string(APPEND asm "asm(\".pushsection .rodata\\n.balign 16\\n.global wingman_web_asset${n}\\n"
                    "wingman_web_asset${n}:\\n.incbin \\\"${file}\\\"\\n"
                    ".global wingman_web_asset${n}_end\\nwingman_web_asset${n}_end:\\n.byte 0\\n"
                    ".popsection\\n\");\n")
  string(APPEND decl "extern \"C\" const char wingman_web_asset${n}[];\n"
                     "extern \"C\" const char wingman_web_asset${n}_end[];\n")
  string(APPEND table "    {\"${url}\", \"${type}\", wingman_web_asset${n}, wingman_web_asset${n}_end},\n")
  math(EXPR n "${n} + 1")
endforeach()
set(assets_cpp ${CMAKE_CURRENT_BINARY_DIR}/assets_data.cpp)
file(CONFIGURE OUTPUT ${assets_cpp} CONTENT
"// Generated by web/CMakeLists.txt: the dashboard's files, embedded with .incbin.
#include \"assets.h\"

@asm@
@decl@
namespace wingman::web::detail {
const std::vector<Asset>& assets() {
  static const std::vector<Asset> table = {
@table@  };
  return table;
}
}  // namespace wingman::web::detail
" @ONLY)
set_source_files_properties(${assets_cpp} PROPERTIES OBJECT_DEPENDS "${files};${vendor_stamp}")

add_library(wingman_web STATIC src/live_server.cpp src/payloads.cpp src/snapshot_json.cpp src/editor_server.cpp
                              src/editor_scenario.cpp src/http_common.cpp src/http_server.cpp
                              src/assets.cpp ${assets_cpp} ${vendor_stamp})
add_library(wingman::web ALIAS wingman_web)
target_include_directories(wingman_web PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                       PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(wingman_web PUBLIC wingman::scenario
                                  PRIVATE wingman::util Boost::boost nlohmann_json::nlohmann_json
                                          Threads::Threads)
wingman_warnings(wingman_web)
