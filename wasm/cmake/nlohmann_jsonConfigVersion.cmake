# Version of the header-only nlohmann_json used by the wasm build: Debian's.
include("/usr/share/cmake/nlohmann_json/nlohmann_jsonConfigVersion.cmake")
