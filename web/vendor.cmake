# The dashboard's front-end files (from npm, pinned by web/package-lock.json) as one flat folder:
#
#   uPlot.iife.min.js  uPlot.min.css  viz-global.js  package-lock.json (the lock they come from)
#
# The host build makes it (build/web/vendor, after `npm ci`); the container image's build stage
# is given it (--build-context web-vendor=build/web/vendor) and needs neither node nor npm.
#
# Included: wingman_web_vendor_check(<dir> <lock>) fails the configure step, naming what is
# missing, when <dir> lacks a file, a file is empty, or <dir>/package-lock.json is not <lock>.
# Run as a script (cmake -DNODE_MODULES=... -DLOCK=... -DVENDOR=... -P vendor.cmake): copies the
# files from an `npm ci` node_modules into VENDOR, failing the same way when one is missing.

# name in the vendor folder | path below node_modules
set(WINGMAN_WEB_VENDOR_FILES
  "uPlot.iife.min.js|uplot/dist/uPlot.iife.min.js"
  "uPlot.min.css|uplot/dist/uPlot.min.css"
  "viz-global.js|@viz-js/viz/dist/viz-global.js")

function(wingman_web_vendor_problems dir lock out)
  set(problems "")
  foreach(entry IN LISTS WINGMAN_WEB_VENDOR_FILES)
    string(REPLACE "|" ";" parts "${entry}")
    list(GET parts 0 name)
    if(NOT EXISTS "${dir}/${name}")
      list(APPEND problems "${dir}/${name} is missing")
    else()
      file(SIZE "${dir}/${name}" size)
      if(size EQUAL 0)
        list(APPEND problems "${dir}/${name} is empty")
      endif()
    endif()
  endforeach()
  if(NOT EXISTS "${dir}/package-lock.json")
    list(APPEND problems "${dir}/package-lock.json is missing (which lock the files come from)")
  else()
    file(SHA256 "${dir}/package-lock.json" have)
    file(SHA256 "${lock}" want)
    if(NOT have STREQUAL want)
      list(APPEND problems "${dir}/package-lock.json differs from ${lock}: the files are stale")
    endif()
  endif()
  set(${out} "${problems}" PARENT_SCOPE)
endfunction()

function(wingman_web_vendor_check dir lock)
  wingman_web_vendor_problems("${dir}" "${lock}" problems)
  if(problems)
    list(JOIN problems "\n  " text)
    message(FATAL_ERROR
      "WINGMAN_WEB_VENDOR_DIR=${dir} does not hold the dashboard's front-end files:\n  ${text}\n"
      "Make them with a host build (`./build.sh build` runs npm ci in web/ and fills "
      "build/web/vendor) and point WINGMAN_WEB_VENDOR_DIR there (for the container image: "
      "--build-context web-vendor=build/web/vendor), or leave WINGMAN_WEB_VENDOR_DIR empty to "
      "run npm ci.")
  endif()
endfunction()

if(CMAKE_SCRIPT_MODE_FILE STREQUAL CMAKE_CURRENT_LIST_FILE)
  foreach(var NODE_MODULES LOCK VENDOR)
    if(NOT DEFINED ${var})
      message(FATAL_ERROR "vendor.cmake: -D${var}=... is required")
    endif()
  endforeach()
  file(MAKE_DIRECTORY "${VENDOR}")
  foreach(entry IN LISTS WINGMAN_WEB_VENDOR_FILES)
    string(REPLACE "|" ";" parts "${entry}")
    list(GET parts 0 name)
    list(GET parts 1 path)
    if(NOT EXISTS "${NODE_MODULES}/${path}")
      message(FATAL_ERROR "npm ci did not install ${NODE_MODULES}/${path}, which the dashboard "
                          "embeds as /vendor/${name}: has the package's layout changed? (web/package-lock.json)")
    endif()
    file(COPY_FILE "${NODE_MODULES}/${path}" "${VENDOR}/${name}" ONLY_IF_DIFFERENT)
  endforeach()
  file(COPY_FILE "${LOCK}" "${VENDOR}/package-lock.json" ONLY_IF_DIFFERENT)
  wingman_web_vendor_problems("${VENDOR}" "${LOCK}" problems)
  if(problems)
    list(JOIN problems "\n  " text)
    message(FATAL_ERROR "after npm ci:\n  ${text}")
  endif()
endif()
