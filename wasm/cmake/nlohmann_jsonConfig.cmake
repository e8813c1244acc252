# nlohmann_json for the wasm build (configure with -Dnlohmann_json_DIR=<repo>/wasm/cmake).
# Debian's own config (/usr/share/cmake/nlohmann_json) exports /usr/include as the include
# directory, which puts the host's glibc headers in front of Emscripten's sysroot
# ("bits/libc-header-start.h not found"). This config exposes only the header-only library:
# a folder in the build tree holding a link to /usr/include/nlohmann.
set(_mf_nlohmann_headers "/usr/include/nlohmann")
if(NOT EXISTS "${_mf_nlohmann_headers}/json.hpp")
  set(nlohmann_json_FOUND FALSE)
  set(nlohmann_json_NOT_FOUND_MESSAGE "${_mf_nlohmann_headers}/json.hpp missing: apt-get install nlohmann-json3-dev")
  return()
endif()
set(_mf_nlohmann_root "${CMAKE_BINARY_DIR}/nlohmann_json-include")
file(MAKE_DIRECTORY "${_mf_nlohmann_root}")
if(NOT EXISTS "${_mf_nlohmann_root}/nlohmann")
  file(CREATE_LINK "${_mf_nlohmann_headers}" "${_mf_nlohmann_root}/nlohmann" SYMBOLIC)
endif()
if(NOT TARGET nlohmann_json::nlohmann_json)
  add_library(nlohmann_json::nlohmann_json INTERFACE IMPORTED)
  set_target_properties(nlohmann_json::nlohmann_json PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${_mf_nlohmann_root}")
endif()
set(nlohmann_json_FOUND TRUE)
