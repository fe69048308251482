# The embind module and its ES wrapper, laid out in build/wasm/wasm/ as a self-contained
# package: avhmm.mjs (the public API), avhmm_wasm.mjs + avhmm_wasm.wasm (the factory).
file(GLOB AVHMM_WASM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(avhmm_wasm ${AVHMM_WASM_SOURCES})
set_target_properties(avhmm_wasm PROPERTIES SUFFIX ".mjs")
target_link_libraries(avhmm_wasm PRIVATE avhmm::core avhmm_json)
target_compile_options(avhmm_wasm PRIVATE -fno-exceptions)
set(AVHMM_NODE_SHIM ${CMAKE_CURRENT_SOURCE_DIR}/node_esm_shim.js)
target_link_options(avhmm_wasm PRIVATE
  --bind
  -sMODULARIZE=1 -sEXPORT_ES6=1 -sEXPORT_NAME=createAvhmmModule
  -sENVIRONMENT=web,worker,node
  -sALLOW_MEMORY_GROWTH=1
  -sNODEJS_CATCH_EXIT=0 -sNODEJS_CATCH_REJECTION=0
  --extern-pre-js ${AVHMM_NODE_SHIM})
set_property(TARGET avhmm_wasm APPEND PROPERTY LINK_DEPENDS ${AVHMM_NODE_SHIM})

# The hand-written wrapper is copied beside the factory so relative imports work as served.
set(AVHMM_WRAPPER_SRC ${CMAKE_CURRENT_SOURCE_DIR}/avhmm.mjs)
set(AVHMM_WRAPPER_OUT ${CMAKE_CURRENT_BINARY_DIR}/avhmm.mjs)
add_custom_command(OUTPUT ${AVHMM_WRAPPER_OUT}
  COMMAND ${CMAKE_COMMAND} -E copy ${AVHMM_WRAPPER_SRC} ${AVHMM_WRAPPER_OUT}
  DEPENDS ${AVHMM_WRAPPER_SRC}
  COMMENT "Copying the avhmm ES wrapper")
add_custom_target(avhmm_wasm_wrapper ALL DEPENDS ${AVHMM_WRAPPER_OUT})
