# wasm module: embind bindings over the core (see wasm/README.md). Included by the top-level
# CMakeLists.txt under if(EMSCRIPTEN).
#
# Output: an ES6 module factory metricframe_wasm.js + metricframe_wasm.wasm in ${CMAKE_CURRENT_BINARY_DIR},
# copied after every link into MF_WASM_DIST, the folder the web app and tests/wasm load it from.
# Several wasm build trees may exist side by side, so each copies into its own folder by default;
# the canonical build (build/wasm) is configured with -DMF_WASM_DIST=<repo>/build/wasm-dist.

set(MF_WASM_DIST "${CMAKE_BINARY_DIR}/dist" CACHE PATH
    "folder the built metricframe_wasm.js/.wasm are copied to (the web app reads build/wasm-dist)")

# The bindings call loadMeshFromBuffer, computeGeometry, parseDesign and runPipeline: mf_pipeline
# brings every stage.
add_executable(metricframe_wasm bindings.cpp)
target_link_libraries(metricframe_wasm PRIVATE mf_pipeline)
target_compile_options(metricframe_wasm PRIVATE ${MF_WARNINGS} -fexceptions -O3)
set_target_properties(metricframe_wasm PROPERTIES SUFFIX ".js")
target_link_options(metricframe_wasm PRIVATE
  --bind
  -O3
  -fexceptions
  -sALLOW_MEMORY_GROWTH=1
  -sINITIAL_MEMORY=32MB
  -sMAXIMUM_MEMORY=2GB        # 2 GB: the largest a 32-bit wasm heap addresses reliably in every browser
  -sMODULARIZE=1
  -sEXPORT_ES6=1
  -sEXPORT_NAME=createMetricframeModule
  -sENVIRONMENT=web,worker,node
  -sFILESYSTEM=0              # meshes arrive as bytes; no virtual file system is needed
  -sNODEJS_CATCH_EXIT=0       # under node, leave process exit and errors to the host (node:test)
  -sNODEJS_CATCH_REJECTION=0
)
# The threaded build is the same module under another name, metricframe_wasm_threads.{js,wasm} plus
# emscripten's pthread worker metricframe_wasm_threads.worker.js. The core splits its work over at
# most two threads at a time (the caller and one more), so a pool of 2 workers, started with the
# module, is enough: a thread is never waited for before its worker has loaded.
set(MF_WASM_NAME metricframe_wasm)
set(MF_WASM_OUTPUTS "$<TARGET_FILE_DIR:metricframe_wasm>/metricframe_wasm.js"
                    "$<TARGET_FILE_DIR:metricframe_wasm>/metricframe_wasm.wasm")
if(MF_WASM_THREADS)
  set(MF_WASM_NAME metricframe_wasm_threads)
  set_target_properties(metricframe_wasm PROPERTIES OUTPUT_NAME ${MF_WASM_NAME})
  target_link_options(metricframe_wasm PRIVATE -sPTHREAD_POOL_SIZE=2)
  set(MF_WASM_OUTPUTS "$<TARGET_FILE_DIR:metricframe_wasm>/${MF_WASM_NAME}.js"
                      "$<TARGET_FILE_DIR:metricframe_wasm>/${MF_WASM_NAME}.wasm"
                      "$<TARGET_FILE_DIR:metricframe_wasm>/${MF_WASM_NAME}.worker.js")
endif()

add_custom_command(TARGET metricframe_wasm POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E make_directory "${MF_WASM_DIST}"
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${MF_WASM_OUTPUTS} "${MF_WASM_DIST}/"
  COMMENT "${MF_WASM_NAME} → ${MF_WASM_DIST}")
if(MF_WASM_THREADS)
  # node's worker_threads run the worker script as CommonJS only under a .cjs name (package.json says
  # "type": "module"); browsers take the .js.
  add_custom_command(TARGET metricframe_wasm POST_BUILD
    COMMAND ${CMAKE_COMMAND} -E copy_if_different "$<TARGET_FILE_DIR:metricframe_wasm>/${MF_WASM_NAME}.worker.js"
            "${MF_WASM_DIST}/${MF_WASM_NAME}.worker.cjs")
endif()

